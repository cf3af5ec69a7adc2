//! IMU readings out, as the EuRoC MAV dataset's `imu0/data.csv` (docs/math.md §10).

use std::io::Write;

use rayon::prelude::*;

use motion_core::MotionError;
use motion_core::imu::ImuReading;

/// The header line of EuRoC's IMU files, as the dataset writes it.
pub const IMU_HEADER: &str = "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],\
a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]";

/// Rows per parallel work item.
const CHUNK: usize = 8192;

/// Writes `readings` as EuRoC's IMU CSV: the header, then one row
/// `timestamp,wx,wy,wz,ax,ay,az` per reading, the timestamp in integer nanoseconds
/// (`nanoseconds[k]` for reading `k`), the rest as shortest round-trip floats.
///
/// ```
/// use motion_core::imu::ImuReading;
/// use motion_io::write_imu;
/// use motion_core::nalgebra::Vector3;
/// let r = ImuReading { gyro: Vector3::new(0., 0., 0.5), accel: Vector3::new(0., 0., 9.81) };
/// let mut out = Vec::new();
/// write_imu(&[1_403_636_579_758_555_392], &[r], &mut out).unwrap();
/// let text = String::from_utf8(out).unwrap();
/// assert_eq!(text.lines().nth(1).unwrap(), "1403636579758555392,0.0,0.0,0.5,0.0,0.0,9.81");
/// ```
///
/// # Errors
/// [`MotionError::TimestampCount`] unless there is one timestamp per reading;
/// [`MotionError::Io`] when writing fails.
pub fn write_imu<W: Write + ?Sized>(
    nanoseconds: &[i64],
    readings: &[ImuReading],
    out: &mut W,
) -> Result<(), MotionError> {
    if nanoseconds.len() != readings.len() {
        return Err(MotionError::TimestampCount {
            found: nanoseconds.len(),
            poses: readings.len(),
        });
    }
    out.write_all(IMU_HEADER.as_bytes())?;
    out.write_all(b"\n")?;
    let batch = CHUNK * 4 * rayon::current_num_threads();
    for start in (0..readings.len()).step_by(batch) {
        let end = (start + batch).min(readings.len());
        let chunks: Vec<Vec<u8>> = (start..end)
            .into_par_iter()
            .step_by(CHUNK)
            .map(|s| {
                let e = (s + CHUNK).min(end);
                let mut buf = Vec::with_capacity((e - s) * 140);
                let mut float = ryu::Buffer::new();
                for k in s..e {
                    // writing to a Vec cannot fail
                    let _ = write!(buf, "{}", nanoseconds[k]);
                    let r = &readings[k];
                    for x in r.gyro.iter().chain(r.accel.iter()) {
                        buf.push(b',');
                        // -0.0 and 0.0 are the same number to every reader
                        let x = if *x == 0.0 { 0.0 } else { *x };
                        buf.extend_from_slice(float.format(x).as_bytes());
                    }
                    buf.push(b'\n');
                }
                buf
            })
            .collect();
        for chunk in chunks {
            out.write_all(&chunk)?;
        }
    }
    out.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn rows_follow_the_euroc_header_and_read_back() {
        let readings: Vec<ImuReading> = (0..20_000)
            .map(|k| ImuReading {
                gyro: Vector3::new(k as f64 * 1e-3, -0.0, 1.0 / 3.0),
                accel: Vector3::new(0.1, -2.5e-7, 9.81),
            })
            .collect();
        let ns: Vec<i64> = (0..20_000)
            .map(|k| 1_403_636_579_758_555_392 + k * 5_000_000)
            .collect();
        let mut out = Vec::new();
        write_imu(&ns, &readings, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],\
             a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]"
        );
        for (k, line) in lines.enumerate() {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields.len(), 7);
            assert_eq!(fields[0].parse::<i64>().unwrap(), ns[k]);
            assert_eq!(fields[2], "0.0");
            let r = &readings[k];
            let values: Vec<f64> = fields[1..].iter().map(|f| f.parse().unwrap()).collect();
            assert_eq!(values[0], r.gyro.x);
            assert_eq!(values[5], r.accel.z);
            assert_eq!(values[4], r.accel.y);
        }
        assert!(matches!(
            write_imu(&ns[..3], &readings, &mut Vec::new()),
            Err(MotionError::TimestampCount {
                found: 3,
                poses: 20_000
            })
        ));
    }
}
