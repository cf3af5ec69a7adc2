//! The headless screenshot command, end to end: the real binary, no window and no
//! display server.

mod common;

use std::process::{Command, Output};

use common::*;

fn viewer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_motion-viewer"))
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("the motion-viewer binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn screenshot_of_the_bundled_poses_with_every_method() {
    let dir = temp_dir();
    let png = dir.path().join("all.png");
    let out = viewer(&[
        "--screenshot",
        png.to_str().unwrap(),
        "--size",
        "480x300",
        "--show",
        "data,polygon,bspline,dq,polar",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let image = image::open(&png).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (480, 300));
    let region = all(&image);
    assert!(count(&image, is_yellow, region) > 50, "data");
    assert!(count(&image, is_magenta, region) > 200, "dq");
    assert!(count(&image, is_polar_blue, region) > 200, "polar");
    let green = |p: [f32; 3]| {
        let (h, s) = hue_saturation(p);
        (145.0..=160.0).contains(&h) && s > 0.7
    };
    assert!(count(&image, green, region) > 200, "bspline");
}

#[test]
fn screenshot_takes_the_clis_options_and_a_file() {
    let dir = temp_dir();
    let poses = dir.path().join("helix.tum");
    std::fs::write(&poses, helix_tum(30)).unwrap();
    let png = dir.path().join("fit.png");
    let out = viewer(&[
        "--screenshot",
        png.to_str().unwrap(),
        "--size",
        "320x200",
        "--show",
        "dq",
        "--degree",
        "2",
        "--ctrl",
        "8",
        "--params",
        "centripetal",
        "--knots",
        "uniform",
        "--free-ends",
        "--resolution",
        "300",
        poses.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let image = image::open(&png).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (320, 200));
    assert!(count(&image, is_magenta, all(&image)) > 100);
    // data not shown (a few anti-aliased pixels where the red and green world axes meet
    // read as yellow)
    let yellow = count(&image, is_yellow, all(&image));
    assert!(yellow < 20, "data not shown, yet {yellow} yellow pixels");
}

#[test]
fn bad_input_and_bad_options_are_errors_with_exit_status_1() {
    let dir = temp_dir();
    let bad = dir.path().join("bad.txt");
    std::fs::write(&bad, "0 0 0 1\n0 0 zero 1\n").unwrap();
    let png = dir.path().join("x.png");
    let out = viewer(&["--screenshot", png.to_str().unwrap(), bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("line 2, column 5"),
        "{}",
        stderr(&out)
    );
    assert!(!png.exists(), "no picture of nothing");

    let out = viewer(&["--screenshot", png.to_str().unwrap(), "--degree", "9"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("degree 9"), "{}", stderr(&out));

    let out = viewer(&[
        "--screenshot",
        png.to_str().unwrap(),
        "--show",
        "dq",
        "--radius",
        "-2",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("radius"), "{}", stderr(&out));

    let missing = dir.path().join("no/such/dir/x.png");
    let out = viewer(&["--screenshot", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("not a directory"), "{}", stderr(&out));

    // clap's own errors for values that do not parse
    let out = viewer(&["--screenshot", png.to_str().unwrap(), "--method", "slerp"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("[possible values: dq, polar]"),
        "the CLI's message: {}",
        stderr(&out)
    );
}

#[test]
fn no_graphics_adapter_is_a_clear_error() {
    let dir = temp_dir();
    let png = dir.path().join("x.png");
    // a Vulkan loader with no driver to load: no adapter at all
    let out = Command::new(env!("CARGO_BIN_EXE_motion-viewer"))
        .args(["--screenshot", png.to_str().unwrap()])
        .env("VK_ICD_FILENAMES", dir.path().join("none.json"))
        .env("VK_DRIVER_FILES", dir.path().join("none.json"))
        .env("WGPU_BACKEND", "vulkan")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let message = stderr(&out);
    assert!(message.contains("no graphics adapter"), "{message}");
    assert!(message.contains("mesa-vulkan-drivers"), "{message}");
    assert!(!png.exists());
}

#[test]
fn screenshot_reads_the_topic_given_of_a_bag() {
    let dir = temp_dir();
    let bag = two_topic_bag(dir.path());
    let png = dir.path().join("bag.png");
    let (png_arg, bag_arg) = (png.to_str().unwrap(), bag.to_str().unwrap());
    let args = |topic: Option<&'static str>| {
        let mut args = vec!["--screenshot", png_arg, "--size", "160x100"];
        if let Some(t) = topic {
            args.extend(["--topic", t]);
        }
        args.push(bag_arg);
        args
    };
    let out = viewer(&args(None));
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(
        e.contains("several topics of poses") && e.contains("/b"),
        "{e}"
    );
    assert!(!png.exists());
    let out = viewer(&args(Some("/b")));
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        image::open(&png).unwrap().to_rgba8().dimensions(),
        (160, 100)
    );
    let out = viewer(&args(Some("/c")));
    assert!(!out.status.success());
    assert!(stderr(&out).contains("/c"), "{}", stderr(&out));
}

#[test]
fn screenshot_reads_the_overlay_topic_given_of_its_bag() {
    let dir = temp_dir();
    let bag = two_topic_bag(dir.path());
    let png = dir.path().join("overlay.png");
    let (png_arg, bag_arg) = (png.to_str().unwrap(), bag.to_str().unwrap());
    let args = |topic: Option<&'static str>| {
        let mut args = vec!["--screenshot", png_arg, "--size", "160x100"];
        args.extend(["--overlay", bag_arg]);
        if let Some(t) = topic {
            args.extend(["--overlay-topic", t]);
        }
        args
    };
    let out = viewer(&args(None));
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(
        e.contains("--overlay") && e.contains("several topics of poses") && e.contains("/b"),
        "{e}"
    );
    assert!(!png.exists());
    let out = viewer(&args(Some("/b")));
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        image::open(&png).unwrap().to_rgba8().dimensions(),
        (160, 100)
    );
    let out = viewer(&args(Some("/c")));
    assert!(!out.status.success());
    assert!(stderr(&out).contains("/c"), "{}", stderr(&out));
}
