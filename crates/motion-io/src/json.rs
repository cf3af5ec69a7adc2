//! The JSON pose format.

use serde::Deserialize;

use crate::{InputFormat, Renormalised, Trajectory};
use motion_core::ParseProblem;
use motion_core::{MotionError, Pose};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    poses: Vec<JsonPose>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonPose {
    rotation: [f64; 4],
    translation: [f64; 3],
    #[serde(default)]
    time: Option<f64>,
}

/// Parses `{"poses": [{"rotation": [x,y,z,w], "translation": [x,y,z], "time": t?}, ...]}`.
pub(super) fn parse(bytes: &[u8]) -> Result<Trajectory, MotionError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let file: File = serde_json::from_slice(bytes).map_err(|e| MotionError::Parse {
        line: e.line().max(1),
        column: e.column().max(1),
        problem: ParseProblem::Json {
            message: json_message(&e),
        },
    })?;
    if file.poses.is_empty() {
        return Err(MotionError::Empty {
            expected: InputFormat::Json.example(),
        });
    }
    let starts = element_starts(bytes);
    let at = |k: usize| starts.get(k).copied().unwrap_or((1, 1));
    let timed = file.poses[0].time.is_some();
    let mut poses = Vec::with_capacity(file.poses.len());
    let mut timestamps = Vec::with_capacity(if timed { file.poses.len() } else { 0 });
    let mut renormalised = None;
    for (k, p) in file.poses.iter().enumerate() {
        let pose = Pose::try_from_xyzw(p.rotation, p.translation).map_err(|problem| {
            let (line, column) = at(k);
            MotionError::Parse {
                line,
                column,
                problem: problem.into(),
            }
        })?;
        Renormalised::note(
            &mut renormalised,
            k,
            p.rotation.iter().map(|v| v * v).sum::<f64>().sqrt(),
        );
        poses.push(pose);
        match (timed, p.time) {
            (true, Some(t)) => timestamps.push(t),
            (false, None) => {}
            _ => {
                let (line, column) = at(k);
                let message = format!(
                    "pose {k} {} a \"time\" while pose 0 {}: give every pose a time or none",
                    if timed { "lacks" } else { "has" },
                    if timed { "has one" } else { "has none" }
                );
                return Err(MotionError::Parse {
                    line,
                    column,
                    problem: ParseProblem::Json { message },
                });
            }
        }
    }
    let lines = starts
        .iter()
        .map(|&(l, _)| u32::try_from(l).unwrap_or(u32::MAX))
        .collect();
    Ok(Trajectory {
        poses,
        timestamps: if timed {
            Some(crate::Timestamps::from_seconds(timestamps)?)
        } else {
            None
        },
        format: InputFormat::Json,
        lines,
        renormalised,
        notes: Vec::new(),
    })
}

/// serde_json's message without its own " at line L column C" (we say it first).
fn json_message(e: &serde_json::Error) -> String {
    let message = e.to_string();
    let message = match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message,
    };
    format!("{message}; {}", InputFormat::Json.example())
}

/// Line and column of each element of the top-level `"poses"` array, by a scan that
/// tracks strings and nesting (the document has already parsed).
fn element_starts(bytes: &[u8]) -> Vec<(usize, usize)> {
    let mut starts = Vec::new();
    let (mut line, mut column) = (1, 0);
    let mut depth = 0usize;
    let mut in_string = false;
    let mut escaped = false;
    let mut last_key: Vec<u8> = Vec::new();
    let mut key_start = None;
    let mut in_poses = false;
    let mut expect_element = false;
    for (i, &b) in bytes.iter().enumerate() {
        if b == b'\n' {
            line += 1;
            column = 0;
            continue;
        }
        // count characters, not bytes
        if b & 0xC0 != 0x80 {
            column += 1;
        }
        if in_string {
            if escaped {
                escaped = false;
            } else if b == b'\\' {
                escaped = true;
            } else if b == b'"' {
                in_string = false;
                if let Some(s) = key_start.take() {
                    last_key = bytes[s..i].to_vec();
                }
            }
            continue;
        }
        if expect_element && !b.is_ascii_whitespace() && b != b']' {
            starts.push((line, column));
            expect_element = false;
        }
        match b {
            b'"' => {
                in_string = true;
                if depth == 1 {
                    key_start = Some(i + 1);
                }
            }
            b'[' | b'{' => {
                depth += 1;
                if b == b'[' && depth == 2 && last_key == b"poses" {
                    in_poses = true;
                    expect_element = true;
                }
            }
            b']' | b'}' => {
                if in_poses && depth == 2 {
                    in_poses = false;
                }
                depth = depth.saturating_sub(1);
            }
            b',' if in_poses && depth == 2 => expect_element = true,
            _ => {}
        }
    }
    starts
}

#[cfg(test)]
mod tests {
    use crate::parse_poses;
    use motion_core::MotionError;

    #[test]
    fn reads_poses_and_times() {
        let text = r#"{"poses": [
            {"rotation": [0, 0, 0, 1], "translation": [1, 2, 3], "time": 0.5},
            {"rotation": [0, 0, 1, 1], "translation": [4, 5, 6], "time": 1.5}
        ]}"#;
        let t = parse_poses(text.as_bytes(), None).unwrap();
        assert_eq!(t.poses.len(), 2);
        assert_eq!(
            t.timestamps.as_ref().unwrap().seconds(),
            Some(&[0.5, 1.5][..])
        );
        assert_eq!(t.line_of(1), Some(3));
    }

    #[test]
    fn errors_point_into_the_document() {
        let zero = "{\"poses\": [\n {\"rotation\": [0,0,0,1], \"translation\": [0,0,0]},\n  {\"rotation\": [0,0,0,0], \"translation\": [0,0,0]}]}";
        let e = parse_poses(zero.as_bytes(), None).unwrap_err();
        assert!(
            matches!(
                e,
                MotionError::Parse {
                    line: 3,
                    column: 3,
                    ..
                }
            ),
            "{e}"
        );
        let bad = "{\"poses\": [{\"rotation\": [0,0,0], \"translation\": [0,0,0]}]}";
        let e = parse_poses(bad.as_bytes(), None).unwrap_err().to_string();
        assert!(e.starts_with("line 1, column "), "{e}");
        assert!(e.contains("expected {\"poses\""), "{e}");
        let e = parse_poses(b"{\"poses\": []}", None).unwrap_err();
        assert!(matches!(e, MotionError::Empty { .. }));
    }
}
