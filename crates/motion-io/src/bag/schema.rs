//! The `ros2msg` (and ROS 1 `ros1msg`) schema texts of the message types that carry
//! poses, and the check that a file's schema lays out the same fields as ours.
//!
//! A `ros2msg` schema is the message's `.msg` text, then each type it uses after a
//! line of `=` and `MSG: package/Name` (as rosbag2 writes them). Both texts are
//! flattened to their leaf fields (`pose.position.x: float64`), comments, default
//! values and constants dropped; the first leaf that differs is named.

use std::collections::HashMap;

/// `builtin_interfaces/msg/Time`, `std_msgs/msg/Header` and `geometry_msgs/msg/Pose`
/// with theirs, as they follow a message's own text.
const HEADER: &str =
    "================================================================================
MSG: std_msgs/Header
# Standard metadata for higher-level stamped data types.
# This is generally used to communicate timestamped data
# in a particular coordinate frame.

# Two-integer timestamp that is expressed as seconds and nanoseconds.
builtin_interfaces/Time stamp

# Transform frame with which this data is associated.
string frame_id

================================================================================
MSG: builtin_interfaces/Time
# This message communicates ROS Time defined here:
# https://design.ros2.org/articles/clock_and_time.html

# The seconds component, valid over all int32 values.
int32 sec

# The nanoseconds component, valid in the range [0, 10e9).
uint32 nanosec
";

/// ROS 1's `std_msgs/Header`, as a ROS 1 bag's `message_definition` holds it.
const HEADER1: &str =
    "================================================================================
MSG: std_msgs/Header
# Standard metadata for higher-level stamped data types.
uint32 seq
# Two-integer timestamp that is expressed as:
# * stamp.sec: seconds (stamp_secs) since epoch
# * stamp.nsec: nanoseconds since stamp_secs
time stamp
# Frame this data is associated with
string frame_id
";

const POSE: &str =
    "================================================================================
MSG: geometry_msgs/Pose
# A representation of pose in free space, composed of position and orientation.

Point position
Quaternion orientation

================================================================================
MSG: geometry_msgs/Point
# This contains the position of a point in free space
float64 x
float64 y
float64 z

================================================================================
MSG: geometry_msgs/Quaternion
# This represents an orientation in free space in quaternion form.

float64 x 0
float64 y 0
float64 z 0
float64 w 1
";

const POSE_WITH_COVARIANCE: &str =
    "================================================================================
MSG: geometry_msgs/PoseWithCovariance
# This represents a pose in free space with uncertainty.

Pose pose

# Row-major representation of the 6x6 covariance matrix
float64[36] covariance
";

const VECTOR3: &str =
    "================================================================================
MSG: geometry_msgs/Vector3
# This represents a vector in free space.

float64 x
float64 y
float64 z
";

/// The `ros2msg` schema of `geometry_msgs/msg/PoseStamped`, what MCAP files we write
/// carry.
pub fn pose_stamped() -> String {
    format!(
        "# A Pose with reference coordinate frame and timestamp\n\nstd_msgs/Header header\nPose pose\n\n{HEADER}\n{POSE}"
    )
}

const TRANSFORM_STAMPED: &str =
    "std_msgs/Header header\nstring child_frame_id\nTransform transform\n";

/// `geometry_msgs/msg/Transform` and the types it uses, as they follow a message's text.
fn transform() -> String {
    format!(
        "================================================================================\n\
         MSG: geometry_msgs/Transform\nVector3 translation\nQuaternion rotation\n\n{VECTOR3}\n\
         ================================================================================\n\
         MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
    )
}

/// The `ros2msg` schema of `tf2_msgs/msg/TFMessage`, as rosbag2 writes it for `/tf`.
pub fn tf_message() -> String {
    format!(
        "geometry_msgs/TransformStamped[] transforms\n\n\
         ================================================================================\n\
         MSG: geometry_msgs/TransformStamped\n{TRANSFORM_STAMPED}\n{HEADER}\n{}",
        transform()
    )
}

/// The ROS 1 message definition of `kind`: ROS 2's with ROS 1's `Header`.
pub fn ros1_schema_text(kind: super::msg::MessageType) -> String {
    ros1_of(&schema_text(kind))
}

/// The ROS 1 message definition of `tf2_msgs/TFMessage` (and of `tf/tfMessage`, the
/// same fields).
pub fn ros1_tf_message() -> String {
    ros1_of(&tf_message())
}

/// A `ros2msg` text of ours as ROS 1 writes it: its `Header` with `seq` and `time`.
fn ros1_of(text: &str) -> String {
    text.replace(HEADER, HEADER1)
        .replace("std_msgs/Header header\n", "Header header\n")
}

/// The `ros2msg` schema of `type_name` (one of [`super::msg::MessageType`]'s).
pub fn schema_text(kind: super::msg::MessageType) -> String {
    use super::msg::MessageType as T;
    match kind {
        T::PoseStamped => pose_stamped(),
        T::PoseWithCovarianceStamped => format!(
            "# This expresses an estimated pose with a reference coordinate frame and timestamp\n\n\
             std_msgs/Header header\nPoseWithCovariance pose\n\n{HEADER}\n{POSE_WITH_COVARIANCE}\n{POSE}"
        ),
        T::TransformStamped => format!("{TRANSFORM_STAMPED}\n{HEADER}\n{}", transform()),
        T::Odometry => format!(
            "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n\
             geometry_msgs/TwistWithCovariance twist\n\n{HEADER}\n{POSE_WITH_COVARIANCE}\n{POSE}\n\
             ================================================================================\n\
             MSG: geometry_msgs/TwistWithCovariance\nTwist twist\nfloat64[36] covariance\n\n\
             ================================================================================\n\
             MSG: geometry_msgs/Twist\nVector3 linear\nVector3 angular\n\n{VECTOR3}"
        ),
        T::Path => format!(
            "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n\n{HEADER}\n\
             ================================================================================\n\
             MSG: geometry_msgs/PoseStamped\nstd_msgs/Header header\nPose pose\n\n{POSE}"
        ),
    }
}

/// ROS's primitive field types.
const PRIMITIVES: [&str; 18] = [
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string", "wstring", "octet", "duration", "time",
];

/// One leaf field: its dotted path and primitive type (with any array suffix).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Leaf {
    pub path: String,
    pub ty: String,
}

/// How a schema differs from the expected one: the field and what differs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Difference {
    pub field: String,
    pub difference: String,
}

/// `pkg/msg/Name` and `pkg/Name` are one type; `Name` alone is of the package it is
/// used in, except ROS 1's `Header`, which is `std_msgs/Header` everywhere.
fn normalise(ty: &str, package: &str) -> String {
    let parts: Vec<&str> = ty.split('/').collect();
    match parts.as_slice() {
        ["Header"] => "std_msgs/Header".into(),
        [name] => format!("{package}/{name}"),
        [pkg, "msg", name] => format!("{pkg}/{name}"),
        _ => ty.to_string(),
    }
}

/// A schema's sections: each type's fields `(type, name)`; the first section's type is
/// `main`.
fn sections(text: &str, main: &str) -> HashMap<String, Vec<(String, String)>> {
    let mut out: HashMap<String, Vec<(String, String)>> = HashMap::new();
    let mut current = normalise(main, "");
    out.entry(current.clone()).or_default();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with("===") {
            continue;
        }
        if let Some(name) = line.strip_prefix("MSG:") {
            current = normalise(name.trim(), "");
            out.entry(current.clone()).or_default();
            continue;
        }
        let mut words = line.split_whitespace();
        let (Some(ty), Some(name)) = (words.next(), words.next()) else {
            continue;
        };
        // constants (`uint8 X=1`, `uint8 X = 1`) are not fields
        if name.contains('=') || words.next() == Some("=") {
            continue;
        }
        if let Some(fields) = out.get_mut(&current) {
            fields.push((ty.to_string(), name.to_string()));
        }
    }
    out
}

/// The leaf fields of `main` in `text`, or the field whose type the text lacks.
pub fn leaves(text: &str, main: &str) -> Result<Vec<Leaf>, Difference> {
    let sections = sections(text, main);
    let mut out = Vec::new();
    flatten(&sections, &normalise(main, ""), "", &mut out, 0)?;
    Ok(out)
}

fn flatten(
    sections: &HashMap<String, Vec<(String, String)>>,
    ty: &str,
    prefix: &str,
    out: &mut Vec<Leaf>,
    depth: usize,
) -> Result<(), Difference> {
    let missing = |field: &str, what: String| Difference {
        field: field.to_string(),
        difference: what,
    };
    if depth > 16 {
        return Err(missing(
            prefix,
            "the types nest too deep (recursive?)".into(),
        ));
    }
    let package = ty.split('/').next().unwrap_or("");
    let Some(fields) = sections.get(ty) else {
        return Err(missing(prefix, format!("the schema does not define {ty}")));
    };
    for (field_ty, name) in fields {
        let path = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        let (base, array) = match field_ty.find('[') {
            Some(i) => field_ty.split_at(i),
            None => (field_ty.as_str(), ""),
        };
        // bounded strings (`string<=10`) are strings
        let base = base.split("<=").next().unwrap_or(base);
        if PRIMITIVES.contains(&base) {
            out.push(Leaf {
                path,
                ty: format!("{base}{array}"),
            });
        } else {
            let nested = normalise(base, package);
            let path = format!("{path}{array}");
            flatten(sections, &nested, &path, out, depth + 1)?;
        }
    }
    Ok(())
}

/// Checks that schema `text` of type `main` has the leaf fields of `expected`, in
/// order; the first that differs is named.
pub fn check(text: &str, main: &str, expected: &[Leaf]) -> Result<(), Difference> {
    let found = leaves(text, main)?;
    for (k, want) in expected.iter().enumerate() {
        match found.get(k) {
            None => {
                return Err(Difference {
                    field: want.path.clone(),
                    difference: format!("missing (expected {} {})", want.ty, want.path),
                });
            }
            Some(got) if got != want => {
                let difference = if got.path == want.path {
                    format!("it is {} in the file, expected {}", got.ty, want.ty)
                } else {
                    format!(
                        "the file has {} {} there, expected {} {}",
                        got.ty, got.path, want.ty, want.path
                    )
                };
                return Err(Difference {
                    field: want.path.clone(),
                    difference,
                });
            }
            Some(_) => {}
        }
    }
    if let Some(extra) = found.get(expected.len()) {
        return Err(Difference {
            field: extra.path.clone(),
            difference: format!("the file has an extra field {} {}", extra.ty, extra.path),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_stamped_flattens_to_its_leaves() {
        let leaves = leaves(&pose_stamped(), "geometry_msgs/msg/PoseStamped").unwrap();
        let paths: Vec<String> = leaves
            .iter()
            .map(|l| format!("{} {}", l.ty, l.path))
            .collect();
        assert_eq!(
            paths,
            [
                "int32 header.stamp.sec",
                "uint32 header.stamp.nanosec",
                "string header.frame_id",
                "float64 pose.position.x",
                "float64 pose.position.y",
                "float64 pose.position.z",
                "float64 pose.orientation.x",
                "float64 pose.orientation.y",
                "float64 pose.orientation.z",
                "float64 pose.orientation.w",
            ]
        );
    }

    #[test]
    fn a_changed_type_is_named() {
        let expected = leaves(&pose_stamped(), "geometry_msgs/msg/PoseStamped").unwrap();
        let text = pose_stamped().replacen("float64 y\n", "float32 y\n", 1);
        let e = check(&text, "geometry_msgs/msg/PoseStamped", &expected).unwrap_err();
        assert_eq!(e.field, "pose.position.y");
        assert_eq!(e.difference, "it is float32 in the file, expected float64");
        let text = pose_stamped().replace(
            "MSG: builtin_interfaces/Time",
            "MSG: builtin_interfaces/Tme",
        );
        let e = check(&text, "geometry_msgs/msg/PoseStamped", &expected).unwrap_err();
        assert_eq!(e.field, "header.stamp");
    }

    #[test]
    fn tf_message_flattens_to_its_transforms() {
        let tf = leaves(&tf_message(), super::super::msg::TF_MESSAGE).unwrap();
        let paths: Vec<String> = tf.iter().map(|l| format!("{} {}", l.ty, l.path)).collect();
        assert_eq!(paths.len(), 3 + 1 + 7);
        assert_eq!(paths[3], "string transforms[].child_frame_id");
        assert_eq!(paths[10], "float64 transforms[].transform.rotation.w");
        let single = leaves(
            &schema_text(super::super::msg::MessageType::TransformStamped),
            "geometry_msgs/msg/TransformStamped",
        )
        .unwrap();
        assert_eq!(single.len(), tf.len());
    }

    #[test]
    fn path_and_odometry_flatten_through_arrays() {
        use super::super::msg::MessageType;
        let path = leaves(&schema_text(MessageType::Path), "nav_msgs/msg/Path").unwrap();
        assert_eq!(path[3].path, "poses[].header.stamp.sec");
        assert_eq!(path.len(), 3 + 10);
        let odom = leaves(&schema_text(MessageType::Odometry), "nav_msgs/msg/Odometry").unwrap();
        assert_eq!(odom.len(), 3 + 1 + 7 + 1 + 6 + 1);
        assert_eq!(odom[11].ty, "float64[36]");
    }

    #[test]
    fn ros1_headers_have_seq_and_time() {
        use super::super::msg::MessageType;
        for kind in MessageType::ALL {
            let text = ros1_schema_text(kind);
            let ros1 = leaves(&text, &kind.name().replace("/msg/", "/")).unwrap();
            let ros2 = leaves(&schema_text(kind), kind.name()).unwrap();
            // one more leaf per header: seq (Path has a header per pose, too)
            assert_eq!(ros1[0].path, "header.seq", "{kind:?}");
            assert_eq!(
                (ros1[1].path.as_str(), ros1[1].ty.as_str()),
                ("header.stamp", "time"),
                "{kind:?}"
            );
            // seq is added, sec and nanosec become one time
            assert_eq!(ros1.len(), ros2.len(), "{kind:?}");
        }
    }
}
