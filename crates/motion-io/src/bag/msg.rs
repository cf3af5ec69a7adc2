//! The messages that carry poses, as serde structs: ROS 2's in their CDR layout, ROS
//! 1's in its own serialisation (the same fields, but a `Header` with `seq` and a
//! `time` of unsigned seconds), generic over the header.

use serde::de::DeserializeOwned;
use serde::de::{self, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The message types read as poses (docs/math.md §15).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageType {
    /// `geometry_msgs/msg/PoseStamped`: its pose.
    PoseStamped,
    /// `geometry_msgs/msg/PoseWithCovarianceStamped`: the mean.
    PoseWithCovarianceStamped,
    /// `geometry_msgs/msg/TransformStamped`: its transform.
    TransformStamped,
    /// `nav_msgs/msg/Odometry`: its pose.
    Odometry,
    /// `nav_msgs/msg/Path`: every pose of the last message.
    Path,
}

impl MessageType {
    /// Every type.
    pub const ALL: [Self; 5] = [
        Self::PoseStamped,
        Self::PoseWithCovarianceStamped,
        Self::TransformStamped,
        Self::Odometry,
        Self::Path,
    ];

    /// The ROS 2 name, `package/msg/Name`.
    pub fn name(self) -> &'static str {
        match self {
            Self::PoseStamped => "geometry_msgs/msg/PoseStamped",
            Self::PoseWithCovarianceStamped => "geometry_msgs/msg/PoseWithCovarianceStamped",
            Self::TransformStamped => "geometry_msgs/msg/TransformStamped",
            Self::Odometry => "nav_msgs/msg/Odometry",
            Self::Path => "nav_msgs/msg/Path",
        }
    }

    /// The type of a schema name, `pkg/msg/Name` or ROS 1's `pkg/Name`.
    pub fn from_name(name: &str) -> Option<Self> {
        let normal = name.replace("/msg/", "/");
        Self::ALL
            .into_iter()
            .find(|t| t.name().replace("/msg/", "/") == normal)
    }
}

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stamp {
    pub sec: i32,
    pub nanosec: u32,
}

impl Stamp {
    /// Integer nanoseconds, or `None` when `nanosec` is not below 1e9.
    #[cfg(test)]
    pub fn nanoseconds(self) -> Option<i64> {
        (self.nanosec < 1_000_000_000)
            .then(|| self.sec as i64 * 1_000_000_000 + self.nanosec as i64)
    }

    /// The stamp of integer nanoseconds, `None` beyond `int32` seconds.
    pub fn from_nanoseconds(ns: i64) -> Option<Self> {
        let sec = i32::try_from(ns.div_euclid(1_000_000_000)).ok()?;
        Some(Self {
            sec,
            nanosec: ns.rem_euclid(1_000_000_000) as u32,
        })
    }
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Stamp,
    pub frame_id: String,
}

/// ROS 1's `time`: unsigned seconds and nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Time1 {
    pub secs: u32,
    pub nsecs: u32,
}

/// ROS 1's `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header1 {
    pub seq: u32,
    pub stamp: Time1,
    pub frame_id: String,
}

/// A header, ROS 2's or ROS 1's: its stamp as seconds and nanoseconds (checked later:
/// the nanoseconds may be out of range in a damaged message), and its frame.
pub trait Stamped {
    /// `(seconds, nanoseconds)`.
    fn stamp(&self) -> (i64, u32);
    /// `frame_id`.
    fn frame_id(&self) -> &str;
}

impl Stamped for Header {
    fn stamp(&self) -> (i64, u32) {
        (self.stamp.sec.into(), self.stamp.nanosec)
    }
    fn frame_id(&self) -> &str {
        &self.frame_id
    }
}

impl Stamped for Header1 {
    fn stamp(&self) -> (i64, u32) {
        (self.stamp.secs.into(), self.stamp.nsecs)
    }
    fn frame_id(&self) -> &str {
        &self.frame_id
    }
}

/// `geometry_msgs/msg/Point` and `Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped<H = Header> {
    pub header: H,
    pub pose: Pose,
}

/// A row-major 6x6 covariance, `float64[36]`: CDR writes a fixed array without its
/// length, as a tuple (serde derives arrays up to 32 only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance(pub [f64; 36]);

impl<'de> Deserialize<'de> for Covariance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Values;
        impl<'de> Visitor<'de> for Values {
            type Value = Covariance;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 float64")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Covariance, A::Error> {
                let mut out = [0.0; 36];
                for (k, v) in out.iter_mut().enumerate() {
                    *v = seq
                        .next_element()?
                        .ok_or_else(|| de::Error::invalid_length(k, &self))?;
                }
                Ok(Covariance(out))
            }
        }
        d.deserialize_tuple(36, Values)
    }
}

impl Serialize for Covariance {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(36)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

/// `geometry_msgs/msg/PoseWithCovariance`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    pub pose: Pose,
    pub covariance: Covariance,
}

/// `geometry_msgs/msg/PoseWithCovarianceStamped`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovarianceStamped<H = Header> {
    pub header: H,
    pub pose: PoseWithCovariance,
}

/// `geometry_msgs/msg/Transform`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/TransformStamped`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped<H = Header> {
    pub header: H,
    pub child_frame_id: String,
    pub transform: Transform,
}

/// The ROS 2 name of `tf2_msgs/msg/TFMessage`, the type of `/tf` and `/tf_static`.
pub const TF_MESSAGE: &str = "tf2_msgs/msg/TFMessage";

/// Whether a schema name is `tf2_msgs/msg/TFMessage`: `pkg/msg/Name`, ROS 1's
/// `pkg/Name`, or ROS 1's older `tf/tfMessage` (the same fields).
pub fn is_tf_message(name: &str) -> bool {
    let normal = name.replace("/msg/", "/");
    normal == "tf2_msgs/TFMessage" || normal == "tf/tfMessage"
}

/// `tf2_msgs/msg/TFMessage`, generic over the header as the pose types are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TfMessage<H = Header> {
    pub transforms: Vec<TransformStamped<H>>,
}

/// `geometry_msgs/msg/Twist`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    pub linear: Vector3,
    pub angular: Vector3,
}

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    pub twist: Twist,
    pub covariance: Covariance,
}

/// `nav_msgs/msg/Odometry`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Odometry<H = Header> {
    pub header: H,
    pub child_frame_id: String,
    pub pose: PoseWithCovariance,
    pub twist: TwistWithCovariance,
}

/// `nav_msgs/msg/Path`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Path<H = Header> {
    pub header: H,
    pub poses: Vec<PoseStamped<H>>,
}

/// A pose as a message holds it: its stamp `(seconds, nanoseconds)`, position and
/// orientation `x y z w`.
pub type StampedPose = ((i64, u32), [f64; 3], [f64; 4]);

fn stamped(header: &impl Stamped, p: Pose) -> StampedPose {
    let (t, q) = (p.position, p.orientation);
    (header.stamp(), [t.x, t.y, t.z], [q.x, q.y, q.z, q.w])
}

/// How a channel's messages are serialised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// ROS 2: CDR after a 4-byte encapsulation header (MCAP's `cdr`, rosbag2's `cdr`).
    Cdr,
    /// ROS 1: little endian, no header, `u32` lengths (MCAP's `ros1`, ROS 1 bags).
    Ros1,
}

/// The 4-byte encapsulation header of a serialised ROS 2 message: CDR, big or little
/// endian (`00 00` / `00 01`), two option bytes.
const ENCAPSULATION: usize = 4;

fn cdr<T: DeserializeOwned>(data: &[u8]) -> Result<T, String> {
    if data.len() < ENCAPSULATION {
        return Err(format!(
            "{} bytes, shorter than the 4-byte CDR encapsulation header",
            data.len()
        ));
    }
    let body = &data[ENCAPSULATION..];
    let decoded = match (data[0], data[1]) {
        (0, 0) => cdr_encoding::from_bytes::<T, byteorder::BigEndian>(body),
        (0, 1) => cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(body),
        (a, b) => {
            return Err(format!(
                "encapsulation {a:02x} {b:02x} is not plain CDR (00 00 or 00 01)"
            ));
        }
    };
    match decoded {
        Ok((value, _)) => Ok(value),
        Err(cdr_encoding::Error::Eof) => Err(format!(
            "its {} bytes end before the message does",
            data.len()
        )),
        Err(e) => Err(e.to_string()),
    }
}

fn ros1<T: DeserializeOwned>(data: &[u8]) -> Result<T, String> {
    let short = || format!("its {} bytes end before the message does", data.len());
    // a chunk (hence a message) of a ROS 1 bag is at most 4 GiB
    let length = u32::try_from(data.len()).map_err(|_| "longer than 4 GiB".to_string())?;
    let mut de = serde_rosmsg::de::Deserializer::new(std::io::Cursor::new(data), length);
    let value = T::deserialize(&mut de).map_err(|e| match e.kind() {
        serde_rosmsg::error::ErrorKind::Overflow | serde_rosmsg::error::ErrorKind::EndOfBuffer => {
            short()
        }
        _ => e.to_string(),
    })?;
    if !de.is_fully_read() {
        return Err(format!(
            "its {} bytes go on after the message ends: the type does not match",
            data.len()
        ));
    }
    Ok(value)
}

/// Decodes one message of any serde type `T` serialised as `encoding` (the types of
/// other readers, e.g. transforms, decode with it too).
pub fn deserialize<T: DeserializeOwned>(encoding: Encoding, data: &[u8]) -> Result<T, String> {
    match encoding {
        Encoding::Cdr => cdr(data),
        Encoding::Ros1 => ros1(data),
    }
}

fn poses<H: Stamped + DeserializeOwned>(
    kind: MessageType,
    encoding: Encoding,
    data: &[u8],
) -> Result<Vec<StampedPose>, String> {
    Ok(match kind {
        MessageType::PoseStamped => {
            let m: PoseStamped<H> = deserialize(encoding, data)?;
            vec![stamped(&m.header, m.pose)]
        }
        MessageType::PoseWithCovarianceStamped => {
            let m: PoseWithCovarianceStamped<H> = deserialize(encoding, data)?;
            vec![stamped(&m.header, m.pose.pose)]
        }
        MessageType::TransformStamped => {
            let m: TransformStamped<H> = deserialize(encoding, data)?;
            let pose = Pose {
                position: m.transform.translation,
                orientation: m.transform.rotation,
            };
            vec![stamped(&m.header, pose)]
        }
        MessageType::Odometry => {
            let m: Odometry<H> = deserialize(encoding, data)?;
            vec![stamped(&m.header, m.pose.pose)]
        }
        MessageType::Path => {
            let m: Path<H> = deserialize(encoding, data)?;
            m.poses
                .into_iter()
                .map(|p| stamped(&p.header, p.pose))
                .collect()
        }
    })
}

/// Decodes one message of type `kind` in `encoding` (ROS 2's CDR bytes with their
/// encapsulation header, or ROS 1's) into its poses.
pub fn decode(
    kind: MessageType,
    encoding: Encoding,
    data: &[u8],
) -> Result<Vec<StampedPose>, String> {
    match encoding {
        Encoding::Cdr => poses::<Header>(kind, encoding, data),
        Encoding::Ros1 => poses::<Header1>(kind, encoding, data),
    }
}

/// The CDR bytes (little endian, encapsulation header first) of a message.
pub fn encode<T: Serialize>(message: &T) -> Result<Vec<u8>, String> {
    let mut out = vec![0, 1, 0, 0];
    cdr_encoding::to_writer::<_, byteorder::LittleEndian, _>(&mut out, message)
        .map_err(|e| e.to_string())?;
    Ok(out)
}

/// The ROS 1 bytes of a message (tests write ROS 1 bags with it).
#[cfg(test)]
pub fn encode_ros1<T: Serialize>(message: &T) -> Vec<u8> {
    // serde_rosmsg writes the total length first, as ROS 1's wire protocol does; a
    // bag's message data does not have it
    let framed = serde_rosmsg::to_vec(message).expect("ROS 1 serialisation");
    framed[4..].to_vec()
}
