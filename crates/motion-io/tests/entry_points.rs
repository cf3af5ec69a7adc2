//! Every public entry point of motion-io, called with arbitrary bytes, counts and
//! values: each returns `Ok` or `Err` and never panics; where it returns `Ok`, a cheap
//! invariant of the result holds (parsed poses are unit, written text has its rows,
//! written poses read back). Integration test: it sees only the public API.

#[path = "../../motion-core/tests/strategies/mod.rs"]
mod strategies;

use motion_core::design::{Residuals, control_motion, fit};
use motion_io::{
    Export, InputFormat, OutputFormat, Time, TimeSpan, parse_poses, read_poses, write_motion,
    write_poses,
};
use proptest::prelude::*;
use strategies::*;

proptest! {
    #[test]
    fn parsing_any_bytes_returns(bytes in prop::collection::vec(any::<u8>(), 0..200),
                                 format in prop::option::of(prop::sample::select(InputFormat::ALL.to_vec()))) {
        let parsed = parse_poses(&bytes, format);
        let read = read_poses(&bytes[..], format);
        prop_assert_eq!(parsed.is_ok(), read.is_ok());
        if let Ok(t) = parsed {
            if let Some(stamps) = &t.timestamps {
                prop_assert_eq!(stamps.len(), t.poses.len());
            }
            for p in &t.poses {
                prop_assert!((p.rotation().norm() - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn parsing_number_lines_returns(rows in prop::collection::vec(prop::collection::vec(wild(), 0..14), 0..8),
                                    json in any::<bool>()) {
        let text: String = if json {
            let poses: Vec<String> = rows.iter().map(|r| format!(
                "{{\"rotation\": {:?}, \"translation\": {:?}}}", r.iter().take(4).collect::<Vec<_>>(),
                r.iter().skip(4).take(3).collect::<Vec<_>>())).collect();
            format!("{{\"poses\": [{}]}}", poses.join(","))
        } else {
            rows.iter().map(|r| r.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(" ") + "\n").collect()
        };
        if let Ok(t) = parse_poses(text.as_bytes(), None) {
            prop_assert!(!t.poses.is_empty());
            prop_assert!(t.poses.iter().all(|p| p.translation().iter().all(|v| v.is_finite())));
        }
    }

    #[test]
    fn writing_poses_returns(poses in any_poses(), stamps in prop::option::of(floats()),
                             format in prop::sample::select(InputFormat::ALL.to_vec())) {
        let mut out = Vec::new();
        if write_poses(&poses, times(&stamps).as_ref(), format, &mut out).is_ok() && tame(&poses) && !poses.is_empty() {
            let back = parse_poses(&out, Some(format));
            prop_assert!(back.is_ok(), "{:?}", back);
            prop_assert_eq!(back.unwrap().poses.len(), poses.len());
        }
    }

    #[test]
    fn writing_fitted_motions_returns(poses in any_poses(), stamps in prop::option::of(floats()),
                                      options in fit_options(), resolution in resolution()) {
        if let Ok(design) = fit(&poses, times(&stamps).as_ref(), &options) {
            let residuals = design.residuals(&poses).expect("a fit has parameters");
            write_everything(&design, resolution, residuals.as_ref().ok());
        }
    }

    #[test]
    fn writing_control_point_motions_returns(poses in any_poses(), options in control_options(),
                                             resolution in resolution()) {
        if let Ok(design) = control_motion(&poses, &options) {
            write_everything(&design, resolution, None);
        }
    }
}

/// Writes the motion in every output format to memory; where that succeeds, the text
/// formats hold a header and `resolution + 1` frames.
fn write_everything(
    design: &motion_core::design::Design,
    resolution: usize,
    residuals: Option<&Residuals>,
) {
    // writing streams frames without a bound on time, so huge resolutions only get checked
    let resolution = if resolution > 40 {
        usize::MAX
    } else {
        resolution
    };
    for format in OutputFormat::ALL {
        for velocities in [false, true] {
            let export = Export {
                design,
                resolution,
                velocities,
                time_span: Some(TimeSpan {
                    first: Time::Seconds(0.0),
                    last: Time::Seconds(f64::NAN),
                }),
                data_times: None,
                residuals,
                gltf: Default::default(),
            };
            let mut out = Vec::new();
            let text_rows = matches!(format, OutputFormat::Csv | OutputFormat::Tum);
            if write_motion(format, &export, &mut out).is_ok() && text_rows {
                let lines = out.split(|&b| b == b'\n').filter(|l| !l.is_empty()).count();
                assert_eq!(lines, resolution + 2, "{format}");
            }
        }
    }
}
