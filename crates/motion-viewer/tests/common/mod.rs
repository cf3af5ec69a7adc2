//! Helpers shared by the viewer's tests: colour classes and image regions.
#![allow(dead_code)]

use image::RgbaImage;

pub mod window;

/// An RGB pixel as 0-255 floats.
pub fn rgb(image: &RgbaImage, x: u32, y: u32) -> [f32; 3] {
    let p = image.get_pixel(x, y).0;
    [f32::from(p[0]), f32::from(p[1]), f32::from(p[2])]
}

/// Hue in degrees and saturation of a pixel.
pub fn hue_saturation([r, g, b]: [f32; 3]) -> (f32, f32) {
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let chroma = max - min;
    if max <= 0.0 || chroma <= 0.0 {
        return (0.0, 0.0);
    }
    let h = if max == r {
        60.0 * (((g - b) / chroma).rem_euclid(6.0))
    } else if max == g {
        60.0 * ((b - r) / chroma + 2.0)
    } else {
        60.0 * ((r - g) / chroma + 4.0)
    };
    (h, chroma / max)
}

/// Lit yellow of the data bodies: hue near 50 degrees, saturated, bright enough.
pub fn is_yellow(p: [f32; 3]) -> bool {
    let (h, s) = hue_saturation(p);
    (38.0..=62.0).contains(&h) && s > 0.6 && p[0] > 90.0
}

/// The dual-quaternion magenta (lit or not): hue near 307 degrees.
pub fn is_magenta(p: [f32; 3]) -> bool {
    let (h, s) = hue_saturation(p);
    (295.0..=320.0).contains(&h) && s > 0.6 && p[0] > 60.0
}

/// The overlay's cyan (lit or not): hue near 180 degrees.
#[allow(dead_code)] // not every test binary draws an overlay
pub fn is_cyan(p: [f32; 3]) -> bool {
    let (h, s) = hue_saturation(p);
    (170.0..=190.0).contains(&h) && s > 0.6 && p[1] > 60.0
}

/// The polar blue (lit or not): hue near 221 degrees, strongly saturated, which the
/// triads' and world axes' paler blue is not.
pub fn is_polar_blue(p: [f32; 3]) -> bool {
    let (h, s) = hue_saturation(p);
    (214.0..=228.0).contains(&h) && s > 0.75 && p[2] > 80.0
}

/// Pixels of `image` inside `(x0, y0)..(x1, y1)` that satisfy `class`.
pub fn count(image: &RgbaImage, class: impl Fn([f32; 3]) -> bool, region: [u32; 4]) -> usize {
    let [x0, y0, x1, y1] = region;
    let mut n = 0;
    for y in y0..y1.min(image.height()) {
        for x in x0..x1.min(image.width()) {
            if class(rgb(image, x, y)) {
                n += 1;
            }
        }
    }
    n
}

/// The whole image as a region.
pub fn all(image: &RgbaImage) -> [u32; 4] {
    [0, 0, image.width(), image.height()]
}

/// Whether some pixel within `radius` of `(x, y)` satisfies `class`.
pub fn near(
    image: &RgbaImage,
    x: f32,
    y: f32,
    radius: i32,
    class: impl Fn([f32; 3]) -> bool,
) -> bool {
    let (cx, cy) = (x.round() as i32, y.round() as i32);
    for dy in -radius..=radius {
        for dx in -radius..=radius {
            let (px, py) = (cx + dx, cy + dy);
            if px >= 0
                && py >= 0
                && (px as u32) < image.width()
                && (py as u32) < image.height()
                && class(rgb(image, px as u32, py as u32))
            {
                return true;
            }
        }
    }
    false
}

/// Pixels that differ by more than `tolerance` in any channel.
pub fn differing(a: &RgbaImage, b: &RgbaImage, region: [u32; 4], tolerance: u8) -> usize {
    let [x0, y0, x1, y1] = region;
    let mut n = 0;
    for y in y0..y1.min(a.height()).min(b.height()) {
        for x in x0..x1.min(a.width()).min(b.width()) {
            let (p, q) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
            if p.iter().zip(q).any(|(u, v)| u.abs_diff(v) > tolerance) {
                n += 1;
            }
        }
    }
    n
}

/// The pose files of the tests, written to a fresh directory.
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary directory")
}

/// A TUM file of `n` poses along a helix, with timestamps.
pub fn helix_tum(n: usize) -> String {
    let mut s = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for k in 0..n {
        let a = k as f64 * 0.4;
        let half = a / 2.0;
        s.push_str(&format!(
            "{} {} {} {} 0 0 {} {}\n",
            k as f64 * 0.1,
            3.0 * a.cos(),
            3.0 * a.sin(),
            0.3 * a,
            half.sin(),
            half.cos()
        ));
    }
    s
}

/// A ROS 2 bag directory of two files, each with 3 poses on its own topic: `/a` at
/// `x = k`, `/b` at `y = k`.
pub fn two_topic_bag(dir: &std::path::Path) -> std::path::PathBuf {
    let bag = dir.join("bag");
    std::fs::create_dir(&bag).unwrap();
    for (t, name) in ["/a", "/b"].into_iter().enumerate() {
        let poses: Vec<motion_core::Pose> = (0..3)
            .map(|k| {
                let mut p = [0.0; 3];
                p[t] = k as f64;
                motion_core::Pose::try_from_xyzw([0., 0., 0., 1.], p).unwrap()
            })
            .collect();
        let ns = (0..3).map(|k| 1_700_000_000_000_000_000 + k * 100_000_000);
        let options = motion_io::McapOptions {
            topic: name.to_owned(),
            ..Default::default()
        };
        let mut out = Vec::new();
        let stamps = motion_io::Timestamps::from_nanoseconds(ns.collect());
        motion_io::write_mcap(&poses, Some(&stamps), &options, &mut out).unwrap();
        std::fs::write(bag.join(format!("run_{t}.mcap")), out).unwrap();
    }
    let yaml = "rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n  relative_file_paths:\n    - run_0.mcap\n    - run_1.mcap\n";
    std::fs::write(bag.join("metadata.yaml"), yaml).unwrap();
    bag
}
