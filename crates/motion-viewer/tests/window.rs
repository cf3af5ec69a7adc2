//! The real window: eframe with wgpu on lavapipe under Xvfb (`scripts/test` installs
//! xvfb and xwd), read back from the X server with `xwd`. The interface tests drive the
//! app in egui_kittest, which has a renderer of its own; this is what draws the window:
//! frames drawn straight into egui's pass, cleared to the view's background, and the
//! side panel kept in a texture while it stays the same.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;
use image::RgbaImage;

/// The window's size.
const SIZE: [u32; 2] = [960, 600];

/// An `xwd` dump (ZPixmap, 32 bits a pixel) as an image.
fn read_xwd(path: &Path) -> RgbaImage {
    let data = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let field = |i: usize| u32::from_be_bytes(data[4 * i..4 * i + 4].try_into().unwrap()) as usize;
    let (header, width, height) = (field(0), field(4), field(5));
    let (lsb_first, bits, stride, colours) = (field(7) == 0, field(11), field(12), field(19));
    assert_eq!(bits, 32, "{}: {bits} bits a pixel", path.display());
    let start = header + 12 * colours;
    RgbaImage::from_fn(width as u32, height as u32, |x, y| {
        let at = start + y as usize * stride + 4 * x as usize;
        let p = &data[at..at + 4];
        let [r, g, b] = if lsb_first {
            [p[2], p[1], p[0]]
        } else {
            [p[1], p[2], p[3]]
        };
        image::Rgba([r, g, b, 255])
    })
}

/// Runs the window, orbiting, in a fresh Xvfb, and dumps the screen twice, half a
/// second apart, once the frame log has printed; returns both and the log.
fn orbiting_window() -> (RgbaImage, RgbaImage, String) {
    let dir = std::env::temp_dir().join(format!("motion-viewer-window-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let home = dir.join("home");
    std::fs::create_dir_all(&home).unwrap();
    // the viewer's frame log prints every 2 s; a minute is plenty for a debug build
    let script = r#"
        "$VIEWER" --size "$SIZE" 2>"$DIR/log" & viewer=$!
        for _ in $(seq 600); do
            grep -q 'frames/s' "$DIR/log" && break
            sleep 0.1
        done
        xwd -root -silent >"$DIR/a.xwd"
        sleep 0.5
        xwd -root -silent >"$DIR/b.xwd"
        kill $viewer
        wait $viewer 2>/dev/null || true
    "#;
    let size = format!("{}x{}", SIZE[0], SIZE[1]);
    let status = Command::new("xvfb-run")
        .args([
            "-a",
            "-s",
            &format!("-screen 0 {size}x24"),
            "sh",
            "-c",
            script,
        ])
        .env("VIEWER", env!("CARGO_BIN_EXE_motion-viewer"))
        .env("SIZE", &size)
        .env("DIR", &dir)
        .env("HOME", &home)
        .env("XDG_DATA_HOME", &home)
        .env("XDG_CONFIG_HOME", &home)
        .env("MOTION_VIEWER_FRAME_LOG", "orbit")
        .status()
        .expect("xvfb-run (scripts/test installs xvfb, xauth and x11-apps)");
    assert!(status.success(), "xvfb-run: {status}");
    let log = std::fs::read_to_string(dir.join("log")).unwrap_or_default();
    let (a, b) = (read_xwd(&dir.join("a.xwd")), read_xwd(&dir.join("b.xwd")));
    let _ = std::fs::remove_dir_all(&dir);
    (a, b, log)
}

fn differing(a: &RgbaImage, b: &RgbaImage, xs: std::ops::Range<u32>) -> usize {
    xs.flat_map(|x| (0..SIZE[1]).map(move |y| (x, y)))
        .filter(|&(x, y)| a.get_pixel(x, y) != b.get_pixel(x, y))
        .count()
}

#[test]
fn the_window_presents_the_orbiting_view_and_keeps_the_panel() {
    let (a, b, log) = orbiting_window();
    assert!(log.contains("frames/s"), "no frame log:\n{log}");
    assert_eq!(a.dimensions(), (SIZE[0], SIZE[1]));
    // the panel (its default width is 340 points) stays, drawn: text in many shades
    let panel = 0..300;
    assert_eq!(differing(&a, &b, panel.clone()), 0, "the panel changed");
    let shades: std::collections::HashSet<_> = panel
        .flat_map(|x| (0..SIZE[1]).map(move |y| (x, y)))
        .map(|(x, y)| a.get_pixel(x, y).0)
        .collect();
    assert!(shades.len() > 20, "{} shades in the panel", shades.len());
    // the view turns from one dump to the next: frames keep being presented
    let view = 400..SIZE[0];
    let moved = differing(&a, &b, view.clone());
    assert!(moved > 2000, "{moved} pixels of the view changed");
    // and it shows the data poses, on the view's background
    for image in [&a, &b] {
        let count = |f: &dyn Fn(u32, u32) -> bool| {
            view.clone()
                .flat_map(|x| (0..SIZE[1]).map(move |y| (x, y)))
                .filter(|&(x, y)| f(x, y))
                .count()
        };
        let yellow = count(&|x, y| is_yellow(rgb(image, x, y)));
        let background = count(&|x, y| image.get_pixel(x, y).0[..3] == [23, 24, 28]);
        assert!(yellow > 100, "{yellow} yellow pixels");
        assert!(background > 100_000, "{background} background pixels");
    }
}
