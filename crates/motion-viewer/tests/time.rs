//! Time in the window: real-time playback of a timestamped file, the plot of speed
//! and acceleration along the played motion, and an overlay (an estimate) compared
//! with the fit at its own timestamps, as `motion-cli fit --at FILE --clip` samples.

mod common;

use common::window::{harness_with, move_slider, scroll_to, settle};

use std::path::{Path, PathBuf};

use clap::Parser as _;
use egui::accesskit::Role;
use egui::{Event, Modifiers, PointerButton, Pos2};
use egui_kittest::kittest::Queryable as _;
use egui_kittest::{Harness, SnapshotOptions};
use motion_core::design::{FitOptions, fit};
use motion_core::{DerivativeOrder, Motion, Pose};
use motion_io::{SampleTimes, TimeUnit, Timestamps};
use motion_tests::{assert_ok, cli};
use motion_viewer::app::overlay::{OVERLAY_COLOUR, OverlayAlign};
use motion_viewer::app::{Action, ExportChoice};
use motion_viewer::input::load::load_path;
use motion_viewer::layers::MotionKind;
use motion_viewer::ui::timeline::{SECONDS_SLIDER, SPEED_SLIDER};
use motion_viewer::{Args, ViewerApp};

/// The first time of the ground truth, a TUM-like absolute time in seconds.
const T0: f64 = 1_305_031_102.0;

/// A ground truth: 50 poses of a helix at 10 Hz from `T0` (4.9 s).
fn ground_truth(k: f64) -> ([f64; 3], f64) {
    let a = 0.25 * k;
    ([2.0 * a.cos(), 2.0 * a.sin(), 0.2 * a], a)
}

fn tum_line(t: f64, p: [f64; 3], yaw: f64) -> String {
    format!(
        "{t:.4} {} {} {} 0 0 {} {}\n",
        p[0],
        p[1],
        p[2],
        (yaw / 2.0).sin(),
        (yaw / 2.0).cos()
    )
}

/// Writes the ground truth and an estimate of it: the same helix at 15 Hz from 0.3 s
/// before the first pose to 0.3 s after the last (so some times are outside), off by
/// a few centimetres of deterministic noise.
fn write_pair(dir: &Path) -> (PathBuf, PathBuf) {
    let mut truth = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for k in 0..50 {
        let (p, yaw) = ground_truth(k as f64);
        truth += &tum_line(T0 + 0.1 * k as f64, p, yaw);
    }
    let mut estimate = String::from("# an estimate at other times\n");
    for j in 0..83 {
        let s = -0.3 + j as f64 / 15.0;
        let (p, yaw) = ground_truth(s * 10.0);
        let noise = [
            0.03 * (1.7 * j as f64).sin(),
            0.02 * (2.3 * j as f64).cos(),
            0.01 * (0.9 * j as f64).sin(),
        ];
        let p = [p[0] + noise[0], p[1] + noise[1], p[2] + noise[2]];
        estimate += &tum_line(T0 + s, p, yaw + 0.01);
    }
    let (a, b) = (dir.join("truth.tum"), dir.join("estimate.tum"));
    std::fs::write(&a, truth).unwrap();
    std::fs::write(&b, estimate).unwrap();
    (a, b)
}

fn args(argv: &[&str]) -> Args {
    Args::try_parse_from(std::iter::once("motion-viewer").chain(argv.iter().copied()))
        .expect("valid options")
}

/// Scrolls the panel until the node labelled `label` (any role) is in the window.
fn reveal_label(h: &mut Harness<'static, ViewerApp>, label: &str) {
    assert!(
        scroll_to(h, |h| h.get_by_label(label).rect()),
        "cannot scroll to {label}"
    );
}

/// The dual-quaternion fit of `file` as motion-cli makes it by default: time
/// parameters from the file's timestamps.
fn core_fit(file: &Path) -> (Motion, motion_io::TimeSpan) {
    let t = load_path(file).unwrap();
    let options = FitOptions {
        params: motion_core::design::Parametrization::Time,
        ..FitOptions::default()
    };
    let design = fit(&t.poses, t.timestamps.as_ref(), &options).unwrap();
    (design.motion, t.time_span().unwrap())
}

/// The parameter of absolute time `text` (seconds), by core's sampling at times.
fn u_of(text: &str, span: motion_io::TimeSpan) -> f64 {
    let at = Timestamps::parse_texts([text], TimeUnit::Seconds).unwrap();
    SampleTimes::at(&at, span, false).unwrap().parameters()[0]
}

/// How many pixels of `region` differ between `a` and `b` (by more than a little in
/// some channel): what drawing the overlay changed.
fn differing(a: &image::RgbaImage, b: &image::RgbaImage, region: [u32; 4]) -> usize {
    let [x0, y0, x1, y1] = region;
    let mut n = 0;
    for y in y0..y1.min(a.height()).min(b.height()) {
        for x in x0..x1.min(a.width()).min(b.width()) {
            let (p, q) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
            if p.iter().zip(q).take(3).any(|(&u, v)| u.abs_diff(v) > 40) {
                n += 1;
            }
        }
    }
    n
}

/// The overlay's cyan as read (where it is not compared), lit or not: its hue,
/// saturated.
fn cyan(p: [f32; 3]) -> bool {
    let (hue, s) = common::hue_saturation(p);
    let (want, _) = common::hue_saturation(OVERLAY_COLOUR.map(|c| c * 255.0));
    (hue - want).abs() < 8.0 && s > 0.6 && p[1] > 60.0
}

fn translation(m: glam::Mat4) -> [f64; 3] {
    let t = m.w_axis;
    [f64::from(t.x), f64::from(t.y), f64::from(t.z)]
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn playback_of_timestamps_runs_in_real_time_with_a_slider_in_seconds() {
    let dir = common::temp_dir();
    let (truth, _) = write_pair(dir.path());
    let mut h = harness_with(args(&[truth.to_str().unwrap()]));
    let axis = h.state().playback_time().expect("real time along the fit");
    // times near 1.3e9 s hold differences to about 3e-7 s
    assert!((axis.seconds() - 4.9).abs() < 1e-6);
    assert!(
        h.query_by_role_and_label(Role::Slider, "u").is_none(),
        "seconds, not u"
    );
    h.get_by_role_and_label(Role::Slider, SPEED_SLIDER);

    // the slider in seconds: halfway along its rail is about 2.45 s
    move_slider(&mut h, SECONDS_SLIDER, 0.5);
    let seconds = axis.seconds_at(h.state().playback().u);
    assert!((1.5..=3.5).contains(&seconds), "{seconds} s");
    h.get_by_label_contains("in the file's time");

    // 1 s of motion per second: 0.25 s on from 1 s is the fit at T0 + 1.25 s
    let (motion, span) = core_fit(&truth);
    let app = h.state_mut();
    app.apply(Action::SetPlaybackU(axis.u_at(1.0)));
    app.apply(Action::TogglePlay);
    app.advance(0.25);
    let expected = motion.pose_at(u_of("1305031103.25", span)).unwrap();
    let shown = translation(app.playback_frame().unwrap());
    let t = expected.translation();
    assert!(
        distance(shown, [t.x, t.y, t.z]) < 1e-4,
        "{shown:?} vs {t:?}"
    );
    assert!((axis.seconds_at(app.playback().u) - 1.25).abs() < 1e-6);

    // at 4x, half a second plays 2 s of motion; past the end it starts again
    app.apply(Action::SetPlaySpeed(4.0));
    app.advance(0.5);
    assert!((axis.seconds_at(app.playback().u) - 3.25).abs() < 1e-6);
    let expected = motion.pose_at(u_of("1305031105.25", span)).unwrap();
    let t = expected.translation();
    let shown = translation(app.playback_frame().unwrap());
    assert!(distance(shown, [t.x, t.y, t.z]) < 1e-4);
    app.advance(0.5);
    assert!((axis.seconds_at(app.playback().u) - (5.25 - axis.seconds())).abs() < 1e-6);
    app.apply(Action::SetPlaySpeed(100.0));
    assert_eq!(app.playback().speed, 8.0, "at most 8x");

    // without time parameters, one pass in the seconds set, on a slider in u
    let mut design = app.settings().design.clone();
    design.fit.params = Some(motion_core::design::Parametrization::Chord);
    app.apply(Action::SetDesign(design));
    settle(&mut h);
    assert!(h.state().playback_time().is_none());
    h.get_by_role_and_label(Role::Slider, "u");
    h.get_by_label("real time needs a fit with time parameters");
}

#[test]
fn the_plot_shows_speeds_and_accelerations_per_second_of_the_played_fit() {
    let dir = common::temp_dir();
    let (truth, _) = write_pair(dir.path());
    let mut h = harness_with(args(&[truth.to_str().unwrap()]));
    let (motion, span) = core_fit(&truth);
    let seconds = span.seconds();
    let r = h.state().motion(MotionKind::DualQuat).unwrap().clone();
    let d = &r.derivatives;
    assert!(d.in_seconds);
    assert!(d.speed.len() >= 1000 && d.speed.len() <= 5000, "thinned");
    assert_eq!(
        d.speed.last().unwrap()[0],
        seconds,
        "x ends at the last time"
    );
    let n = d.speed.len() - 1;
    for k in [n / 7, n / 3, n / 2, 5 * n / 6] {
        let u = k as f64 / n as f64;
        assert!((d.speed[k][0] - u * seconds).abs() < 1e-6, "x in seconds");
        // central differences of core's poses, per second
        let h = 1e-5;
        let (a, m, b) = (
            motion.pose_at(u - h).unwrap(),
            motion.pose_at(u).unwrap(),
            motion.pose_at(u + h).unwrap(),
        );
        let speed = (b.translation() - a.translation()).norm() / (2.0 * h) / seconds;
        let turn = a.angle_to(&b) / (2.0 * h) / seconds;
        let accel = (b.translation() - 2.0 * m.translation() + a.translation()).norm()
            / (h * h)
            / (seconds * seconds);
        let close = |x: f64, y: f64, tol: f64| (x - y).abs() <= tol * (1.0 + y.abs());
        assert!(
            close(d.speed[k][1], speed, 1e-6),
            "{:?} vs {speed}",
            d.speed[k]
        );
        assert!(close(d.angular_speed[k][1], turn, 1e-5), "{turn}");
        assert!(close(d.acceleration[k][1], accel, 1e-3), "{accel}");
        // and core's own accelerations, per second squared
        let f = motion
            .frame_at(u, DerivativeOrder::Acceleration)
            .unwrap()
            .per_time(seconds);
        let alpha = f.acceleration.unwrap().angular.norm();
        assert!(close(d.angular_acceleration[k][1], alpha, 1e-12));
    }
    // a speed of the helix: 2 units of radius at 2.5 rad/s and 0.5 units/s climbing
    let mid = d.speed[n / 2][1];
    assert!(
        (mid - (5.0f64.powi(2) + 0.5f64.powi(2)).sqrt()).abs() < 0.05,
        "{mid}"
    );

    reveal_label(&mut h, "acceleration");
    // a click on the plot moves playback there: further right, later
    let heading = h.get_by_label("Along the played motion").rect();
    let mut clicked = Vec::new();
    for x in [heading.left() + 120.0, heading.left() + 300.0] {
        // below the legend, above the x axis
        let at = Pos2::new(x, heading.bottom() + 100.0);
        h.event(Event::PointerMoved(at));
        h.step();
        for pressed in [true, false] {
            h.event(Event::PointerButton {
                pos: at,
                button: PointerButton::Primary,
                pressed,
                modifiers: Modifiers::NONE,
            });
            h.step();
        }
        settle(&mut h);
        clicked.push(h.state().playback().u);
    }
    assert!(
        0.0 < clicked[0] && clicked[0] < clicked[1] && clicked[1] <= 1.0,
        "{clicked:?}"
    );
    h.get_by_label("acceleration").click();
    h.step();
    settle(&mut h);
    assert!(h.state().plot_acceleration());
}

/// Parses motion-cli's TUM output: `(time text, translation)` per line.
fn tum_rows(text: &str) -> Vec<(String, [f64; 3])> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let v: Vec<&str> = l.split_whitespace().collect();
            let n = |i: usize| v[i].parse::<f64>().unwrap();
            (v[0].to_owned(), [n(1), n(2), n(3)])
        })
        .collect()
}

#[test]
fn an_overlay_is_drawn_and_its_error_is_what_motion_cli_samples_at_its_times() {
    let dir = common::temp_dir();
    let (truth, estimate) = write_pair(dir.path());
    let mut h = harness_with(args(&[
        "--overlay",
        estimate.to_str().unwrap(),
        truth.to_str().unwrap(),
    ]));
    // the overlay as read: its error is that of the poses in the file
    h.state_mut()
        .apply(Action::SetOverlayAlign(OverlayAlign::None));
    settle(&mut h);
    let app = h.state();
    let span_seconds = app.playback_time().unwrap().seconds();
    let overlay = app.overlay().shown.as_ref().expect("the overlay loaded");
    assert_eq!(overlay.trajectory.poses.len(), 83);
    let c = match app.overlay().comparison(MotionKind::DualQuat) {
        Some(Ok(c)) => c.clone(),
        other => panic!("no comparison: {other:?}"),
    };

    // the same sampling by motion-cli: the fit at the estimate's times, clipped
    let run = cli!(dir.path(); "fit", "--at", estimate.to_str().unwrap(), "--clip", "--format", "tum", truth.to_str().unwrap());
    assert_ok!(run);
    let rows = tum_rows(&run.stdout);
    assert!(
        run.stderr
            .contains(&format!("dropped {} of the 83 times", c.dropped)),
        "{}",
        run.stderr
    );
    assert_eq!(rows.len() + c.dropped, 83);
    assert_eq!(c.residuals.per_pose.len(), rows.len());
    let est = load_path(&estimate).unwrap();
    let times = est.timestamps.as_ref().unwrap();
    let errors: Vec<f64> = rows
        .iter()
        .map(|(time, t)| {
            let k = (0..times.len()).find(|&k| times.text(k) == time).unwrap();
            let p: &Pose = &est.poses[k];
            let e = p.translation();
            distance(*t, [e.x, e.y, e.z])
        })
        .collect();
    let max = errors.iter().copied().fold(0.0, f64::max);
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    assert!((c.residuals.max_translation() - max).abs() < 1e-9, "max");
    assert!((c.residuals.rms_translation() - rms).abs() < 1e-9, "RMS");
    assert!(rms > 0.01 && rms < 0.05, "the noise: {rms}");
    // the plotted error is against seconds since the ground truth's first pose
    // (the first estimate time within the truth's is T0 + 0.0333)
    let first = c.series[0].first().unwrap()[0];
    assert!((first - 0.0333).abs() < 1e-6, "{first}");
    assert!(
        c.series[0]
            .iter()
            .all(|p| (0.0..=span_seconds).contains(&p[0]))
    );

    // aligned again (the default), as the view and the snapshot show it
    h.state_mut()
        .apply(Action::SetOverlayAlign(OverlayAlign::Se3));
    settle(&mut h);

    // the table and its note, as --clip warns
    reveal_label(&mut h, "overlay vs dq");
    h.get_by_label("overlay vs polar");
    h.get_by_label_contains(&format!("dropped {} of the 83 overlay poses", c.dropped));

    // drawn coloured by its error
    let image = h.render().unwrap();
    let r = h.state().view_rect().unwrap();
    let region = [
        r.min.x as u32,
        r.min.y as u32,
        r.max.x as u32,
        r.max.y as u32,
    ];

    // the window with the overlay, its table rows and the plots in view
    reveal_label(&mut h, "Edit poses");
    // fit timings differ from run to run, and so does the temporary directory
    let varying: Vec<egui::Rect> = h
        .get_all_by_label_contains(" ms")
        .chain(h.get_all_by_label_contains("estimate.tum"))
        .chain(h.get_all_by_role(Role::TextInput))
        .map(|n| n.rect())
        .collect();
    for rect in varying {
        h.mask(rect);
    }
    h.snapshot_options(
        "overlay_and_plots",
        &SnapshotOptions::new().threshold(1.5).max_failed_pixels(400),
    );

    // closed, it is gone from the view and the table
    h.state_mut().apply(Action::CloseOverlay);
    settle(&mut h);
    assert!(h.query_by_label("overlay vs dq").is_none());
    let closed = h.render().unwrap();
    let drawn = differing(&image, &closed, region);
    assert!(drawn > 300, "overlay drawn: {drawn} pixels");
}

#[test]
fn the_panel_shows_the_statistics_of_the_chosen_metric_alignment_and_offset() {
    use motion_viewer::app::overlay::{OverlayMetric, TimeOffsetChoice};
    use motion_viewer::ui::overlay::number;
    let dir = common::temp_dir();
    let (truth, estimate) = write_pair(dir.path());
    let mut h = harness_with(args(&[
        "--overlay",
        estimate.to_str().unwrap(),
        truth.to_str().unwrap(),
    ]));
    let comparison = |h: &Harness<'static, ViewerApp>| match h
        .state()
        .overlay()
        .comparison(MotionKind::DualQuat)
    {
        Some(Ok(c)) => c.clone(),
        other => panic!("no comparison: {other:?}"),
    };
    // se3 by default: the APE's translation of the aligned estimate, its few cm of noise
    let c = comparison(&h);
    assert_eq!(c.scoring.align, OverlayAlign::Se3);
    assert!(
        c.stats.rmse > 0.01 && c.stats.rmse < 0.05,
        "{}",
        c.stats.rmse
    );
    assert_eq!(c.stats.count, c.residuals.per_pose.len());
    reveal_label(&mut h, "overlay vs dq: APE translation (m), se3 aligned");
    for name in ["rmse", "mean", "median", "std", "min", "max", "count"] {
        assert!(
            !h.get_all_by_label(name).collect::<Vec<_>>().is_empty(),
            "{name}"
        );
    }
    let s = c.stats;
    for v in [s.rmse, s.mean, s.median, s.std, s.min, s.max] {
        h.get_all_by_label(&number(v))
            .next()
            .expect("a statistic shown");
    }
    h.get_all_by_label(&s.count.to_string())
        .next()
        .expect("the count");

    // sim3 shows its scale; an estimated offset its value and standard error
    h.state_mut()
        .apply(Action::SetOverlayAlign(OverlayAlign::Sim3));
    h.state_mut()
        .apply(Action::SetOverlayOffset(TimeOffsetChoice::Estimate));
    settle(&mut h);
    settle(&mut h);
    let c = comparison(&h);
    let offset = c.scoring.offset.expect("an estimated offset");
    // within the range searched (on a helix a time shift is nearly a screw motion,
    // which the alignment mimics: the unit tests check the value on a curve that
    // shows it)
    assert!(offset.seconds.abs() <= 1.0, "{}", offset.seconds);
    let std = offset.std_error.expect("its standard error");
    assert!(std.is_finite() && std > 0.0, "{std}");
    reveal_label(&mut h, "overlay vs dq: APE translation (m), sim3 aligned");
    // (the polar fit's line is like it)
    let line = format!(
        "scale {:.6}, time offset {} s ± {} s (estimated)",
        c.alignment.scale,
        number(offset.seconds),
        number(std)
    );
    h.get_all_by_label(&line).next().expect(&line);
    // "seconds" takes the estimate over, to be adjusted
    reveal_label(&mut h, "time offset");
    h.get_by_role_and_label(Role::Button, "seconds").click();
    h.step();
    assert_eq!(
        h.state().overlay().settings.offset,
        TimeOffsetChoice::Seconds(offset.seconds)
    );
    settle(&mut h);

    // another metric: its name and statistics
    h.state_mut()
        .apply(Action::SetOverlayMetric(OverlayMetric::RpeRotation));
    settle(&mut h);
    let c = comparison(&h);
    assert_eq!(c.stats.count, c.residuals.per_pose.len() - 1, "pairs");
    reveal_label(&mut h, "overlay vs dq: RPE rotation (°), sim3 aligned");

    // too few poses to align: the reason, no statistics
    let few = dir.path().join("few.tum");
    std::fs::write(
        &few,
        format!(
            "{} 2 0 0 0 0 0 1\n{} 1.9 0.5 0.02 0 0 0.1 0.99\n",
            T0 + 0.05,
            T0 + 0.1
        ),
    )
    .unwrap();
    h.state_mut()
        .apply(Action::SetOverlayAlign(OverlayAlign::Se3));
    h.state_mut()
        .apply(Action::SetOverlayOffset(TimeOffsetChoice::Off));
    h.state_mut().apply(Action::OpenOverlay(few));
    settle(&mut h);
    h.get_by_label_contains("the overlay cannot be aligned by se3: 2 poses given");
    assert!(
        h.query_by_label_contains("RPE rotation (°), se3 aligned")
            .is_none()
    );
}

#[test]
fn overlay_errors_say_where_and_what_is_missing() {
    let dir = common::temp_dir();
    let (truth, _) = write_pair(dir.path());
    let bad = dir.path().join("bad.tum");
    std::fs::write(
        &bad,
        "1305031102.0 0 0 0 0 0 0 1\n1305031102.1 0 x 0 0 0 0 1\n",
    )
    .unwrap();
    let untimed = dir.path().join("untimed.txt");
    std::fs::write(&untimed, motion_viewer::DEFAULT_POSES).unwrap();
    let mut h = harness_with(args(&[truth.to_str().unwrap()]));

    // placed like the main file's errors, typed into the overlay's own field
    reveal_label(&mut h, "Load overlay");
    h.state_mut()
        .apply(Action::SetOverlayPathText(bad.display().to_string()));
    h.step();
    h.get_by_role_and_label(Role::Button, "Load overlay")
        .click();
    h.step();
    settle(&mut h);
    let e = h
        .state()
        .overlay()
        .error
        .as_ref()
        .expect("an error")
        .to_string();
    assert!(e.contains("bad.tum: line 2, column 16"), "{e}");
    h.get_by_label_contains("line 2, column 16");
    assert!(h.state().overlay().shown.is_none());

    h.state_mut().apply(Action::OpenOverlay(untimed));
    settle(&mut h);
    h.get_by_label_contains("the overlay has no timestamps");

    // a fit whose parameters are not times cannot be compared at times
    let (_, estimate) = write_pair(dir.path());
    let app = h.state_mut();
    app.apply(Action::OpenOverlay(estimate));
    let mut design = app.settings().design.clone();
    design.fit.params = Some(motion_core::design::Parametrization::Chord);
    app.apply(Action::SetDesign(design));
    settle(&mut h);
    h.get_by_label_contains("the fit's parameters are not times");
    assert!(h.query_by_label("overlay vs dq").is_none());
}

#[test]
fn a_screenshot_draws_the_overlay_and_names_a_bad_one() {
    let dir = common::temp_dir();
    let (truth, estimate) = write_pair(dir.path());
    let (truth, estimate) = (truth.to_str().unwrap(), estimate.to_str().unwrap());
    let out = dir.path().join("shot.png");
    let size = ["--size", "640x400"];
    motion_viewer::headless::run(&args(&[&size[..], &[truth]].concat()), &out).unwrap();
    let without = image::open(&out).unwrap().to_rgba8();
    let with_overlay = [&size[..], &["--overlay", estimate, truth]].concat();
    motion_viewer::headless::run(&args(&with_overlay), &out).unwrap();
    let with = image::open(&out).unwrap().to_rgba8();
    let drawn = differing(&without, &with, common::all(&with));
    assert!(drawn > 200, "{drawn} pixels drawn");
    // compared with the fit, coloured by its error; without a fit to compare with,
    // in its cyan
    let plain = [&size[..], &["--overlay", estimate, "--show", "data", truth]].concat();
    motion_viewer::headless::run(&args(&plain), &out).unwrap();
    let uncompared = image::open(&out).unwrap().to_rgba8();
    let (coloured, flat) = (
        common::count(&with, cyan, common::all(&with)),
        common::count(&uncompared, cyan, common::all(&uncompared)),
    );
    assert!(
        flat > 200 && coloured * 5 < flat,
        "cyan: {coloured} compared, {flat} not"
    );

    let bad = dir.path().join("bad.tum");
    std::fs::write(
        &bad,
        "1305031102.0 0 0 0 0 0 0 1\n1305031102.1 0 x 0 0 0 0 1\n",
    )
    .unwrap();
    let failed = dir.path().join("failed.png");
    let e =
        motion_viewer::headless::run(&args(&["--overlay", bad.to_str().unwrap(), truth]), &failed)
            .unwrap_err();
    let e = format!("{e:#}");
    assert!(
        e.starts_with("--overlay: ") && e.contains("bad.tum: line 2, column 16"),
        "{e}"
    );
    assert!(!failed.exists(), "no image written");
}

#[test]
fn the_overlay_is_read_again_when_its_file_changes() {
    let dir = common::temp_dir();
    let (truth, estimate) = write_pair(dir.path());
    let mut h = harness_with(args(&[
        "--overlay",
        estimate.to_str().unwrap(),
        truth.to_str().unwrap(),
    ]));
    // as read: an alignment would take the move below out
    h.state_mut()
        .apply(Action::SetOverlayAlign(OverlayAlign::None));
    settle(&mut h);
    let rms = |h: &Harness<'static, ViewerApp>| match h
        .state()
        .overlay()
        .comparison(MotionKind::DualQuat)
    {
        Some(Ok(c)) => c.residuals.rms_translation(),
        other => panic!("no comparison: {other:?}"),
    };
    let before = rms(&h);
    // the estimate, every pose 0.5 further along x
    let text = std::fs::read_to_string(&estimate).unwrap();
    let moved: String = text
        .lines()
        .map(
            |l| match l.split_whitespace().collect::<Vec<_>>().as_slice() {
                [t, x, rest @ ..] if !t.starts_with('#') => {
                    let x: f64 = x.parse().unwrap();
                    format!("{t} {} {}\n", x + 0.5, rest.join(" "))
                }
                _ => format!("{l}\n"),
            },
        )
        .collect();
    std::fs::write(&estimate, moved).unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    while (rms(&h) - before).abs() < 0.1 {
        assert!(std::time::Instant::now() < deadline, "not read again");
        std::thread::sleep(std::time::Duration::from_millis(50));
        settle(&mut h);
    }
    assert!(rms(&h) > 0.45, "{}", rms(&h));
}

/// The last key time of each animation of the glTF file at `path`, seconds.
fn last_key_times(path: &Path) -> Vec<f32> {
    let gltf = gltf::Gltf::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let buffer = gltf.blob.clone().expect("a binary glTF");
    gltf.animations()
        .map(|a| {
            let channel = a.channels().next().expect("a channel");
            let times = channel.reader(|_| Some(&buffer)).read_inputs().unwrap();
            times.last().expect("keys")
        })
        .collect()
}

#[test]
fn a_closed_timed_fit_plays_and_exports_the_loops_span() {
    // a loop of 20 poses at 10 Hz from T0 (1.9 s), the last a step before the first:
    // the loop's span is 2.0 s (docs/math.md §16)
    let dir = common::temp_dir();
    let mut text = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for k in 0..20 {
        let a = std::f64::consts::TAU * f64::from(k) / 20.0;
        // a yaw that swings back, so the quaternions close up too
        let p = [2.0 * a.cos(), 2.0 * a.sin(), 0.0];
        text += &tum_line(T0 + 0.1 * f64::from(k), p, 0.3 * a.sin());
    }
    let file = dir.path().join("loop.tum");
    std::fs::write(&file, text).unwrap();
    let mut h = harness_with(args(&["--closed", file.to_str().unwrap()]));
    let state = h.state();
    assert!(state.load_error().is_none(), "{:?}", state.load_error());
    let fit = state.motion_error(MotionKind::DualQuat);
    assert!(fit.is_none(), "{fit:?}");
    let axis = state.playback_time().expect("real time along the fit");
    assert!((axis.seconds() - 2.0).abs() < 1e-6, "{}", axis.seconds());
    h.get_by_label_contains("s of 2.000 s");
    // the open fit of the same poses ends at the last time
    let mut design = h.state().settings().design.clone();
    design.curve.closed = false;
    h.state_mut().apply(Action::SetDesign(design.clone()));
    settle(&mut h);
    let open = h.state().playback_time().unwrap().seconds();
    assert!((open - 1.9).abs() < 1e-6, "{open}");
    design.curve.closed = true;
    h.state_mut().apply(Action::SetDesign(design));
    settle(&mut h);

    // one motion, and every shown one in a scene: keyed to the end of the loop
    let one = dir.path().join("dq.glb");
    h.state_mut().apply(Action::SetExport(ExportChoice {
        kind: MotionKind::DualQuat,
        format: motion_io::OutputFormat::Glb,
        scene: false,
    }));
    h.state_mut().apply(Action::Export(one.clone()));
    assert!(one.exists(), "{:?}", h.state().status());
    let scene = dir.path().join("scene.glb");
    h.state_mut().apply(Action::SetExport(ExportChoice {
        kind: MotionKind::DualQuat,
        format: motion_io::OutputFormat::Glb,
        scene: true,
    }));
    h.state_mut().apply(Action::Export(scene.clone()));
    assert!(scene.exists(), "{:?}", h.state().status());
    for path in [one, scene] {
        let last = last_key_times(&path);
        assert!(!last.is_empty(), "{path:?}");
        for t in last {
            assert!((f64::from(t) - 2.0).abs() < 1e-5, "{path:?}: {t}");
        }
    }
}
