//! The command line: the CLI's option names, plus the viewer's own
//! (`--screenshot`, `--size`, `--show`).

use std::path::PathBuf;

use clap::Parser;
use motion_args::{
    ControlDesignArgs, CurveArgs, DesignArgs, FitDesignArgs, InputFormatArgs, UpArgs,
};
use motion_core::InputFormat;
use motion_core::Method;

use crate::app::state::Settings;
use crate::layers::{Layer, Layers, MotionKind};

/// Design and inspect rational B-spline motions interactively.
///
/// With `--screenshot` one frame is rendered offscreen (no window, no display server)
/// and written as PNG; otherwise a window opens in the state the options describe.
#[derive(Debug, Clone, Default, Parser)]
#[command(name = "motion-viewer", version, about, long_about = None)]
pub struct Args {
    /// A pose file (seed, TUM, EuRoC, KITTI, JSON, an MCAP bag or a ROS 2 bag
    /// directory); the bundled four poses when left out.
    pub file: Option<PathBuf>,

    /// The format of FILE, as motion-cli takes it.
    #[command(flatten)]
    pub input_format: InputFormatArgs,

    /// The topic of FILE's bag to read poses from (its only topic of poses when left
    /// out); the panel lists a bag's topics of poses to choose from.
    #[arg(long, value_name = "TOPIC", requires = "file")]
    pub topic: Option<String>,

    /// Render one frame to this PNG file and exit.
    #[arg(long, value_name = "OUT.png")]
    pub screenshot: Option<PathBuf>,

    /// Image (or window) size in pixels.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<[u32; 2]>,

    /// A second trajectory to show over the first (an estimate against its ground
    /// truth), with its error against the fits at its timestamps.
    #[arg(long, value_name = "FILE")]
    pub overlay: Option<PathBuf>,

    /// The topic of the overlay's bag to read poses from (its only topic of poses when
    /// left out), as `--topic` is for FILE.
    #[arg(long, value_name = "TOPIC", requires = "overlay")]
    pub overlay_topic: Option<String>,

    /// What to show: any of data, polygon, bspline, dq, polar.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub show: Option<Vec<Layer>>,

    /// Which world axis points up in the view, as in motion-cli's glTF output.
    #[command(flatten)]
    pub up: UpArgs,

    /// The design options, as motion-cli spells them. `--method` chooses the image
    /// space of the control-point motion and the one played back (the fits are shown
    /// in both).
    #[command(flatten)]
    pub design: DesignArgs,

    /// Frames per motion, minus one [default: 100, or 4 per knot span where that is
    /// more].
    #[arg(long, value_name = "N")]
    pub resolution: Option<usize>,
}

fn parse_size(s: &str) -> Result<[u32; 2], String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size `{s}` is not WxH, e.g. 1280x800"))?;
    let dim = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| (1..=16384).contains(&n))
            .ok_or_else(|| format!("size `{s}`: `{v}` is not a whole number from 1 to 16384"))
    };
    Ok([dim(w)?, dim(h)?])
}

impl Args {
    /// FILE and the format `--input-format` gives it, for
    /// [`Loader::file_format`](crate::input::load::Loader::file_format).
    pub fn file_format(&self) -> Option<(PathBuf, InputFormat)> {
        self.file.clone().zip(self.input_format.input_format)
    }

    /// How FILE is read: `--input-format` and `--topic`.
    pub fn read_options(&self) -> motion_io::ReadOptions {
        motion_io::ReadOptions::new()
            .format(self.input_format.input_format)
            .topic(self.topic.clone())
    }

    /// FILE and the bag topic `--topic` gives it, for
    /// [`Loader::topic`](crate::input::load::Loader::topic).
    pub fn file_topic(&self) -> Option<(PathBuf, String)> {
        self.file.clone().zip(self.topic.clone())
    }

    /// How the overlay's file is read: its format detected, `--overlay-topic`.
    pub fn overlay_read_options(&self) -> motion_io::ReadOptions {
        motion_io::ReadOptions::new().topic(self.overlay_topic.clone())
    }

    /// The overlay's file and the bag topic `--overlay-topic` gives it.
    pub fn overlay_file_topic(&self) -> Option<(PathBuf, String)> {
        self.overlay.clone().zip(self.overlay_topic.clone())
    }

    /// Applies the options given to `settings`, leaving the rest as they are.
    pub fn apply(&self, settings: &mut Settings) {
        if let Some(show) = &self.show {
            settings.layers = Layers::only(show);
        }
        if let Some(up) = self.up.up {
            settings.up = up;
        }
        take_given(&mut settings.design, &self.design);
        if let Some(m) = self.design.curve.method {
            settings.playback = match m {
                Method::DualQuat => MotionKind::DualQuat,
                Method::Polar => MotionKind::Polar,
            };
        }
        if let Some(r) = self.resolution {
            settings.resolution = Some(r);
        }
    }
}

/// Sets in `design` the options `given` on the command line, leaving the others (the
/// saved ones) as they are. The destructuring is exhaustive: an option added to
/// motion-args must be decided on here.
fn take_given(design: &mut DesignArgs, given: &DesignArgs) {
    let DesignArgs {
        curve:
            CurveArgs {
                degree,
                method,
                no_align,
                radius,
                knots,
                closed,
            },
        fit:
            FitDesignArgs {
                ctrl,
                params,
                free_ends,
                smooth,
            },
        control: ControlDesignArgs { weights },
    } = given.clone();
    let (curve, fit, control) = (&mut design.curve, &mut design.fit, &mut design.control);
    curve.degree = degree.or(curve.degree);
    curve.method = method.or(curve.method);
    curve.no_align |= no_align;
    curve.radius = radius.or(curve.radius);
    curve.knots = knots.or(curve.knots.take());
    curve.closed |= closed;
    fit.ctrl = ctrl.or(fit.ctrl);
    fit.params = params.or(fit.params);
    fit.free_ends |= free_ends;
    fit.smooth = smooth.or(fit.smooth);
    control.weights = weights.or(control.weights.take());
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion_args::Weights;
    use motion_core::design::KnotPlacement;
    use motion_io::UpAxis;

    #[test]
    fn cli_spellings_parse_into_settings() {
        // every design option reaching the motions is tests/cli_agrees.rs's job
        let args = Args::try_parse_from([
            "motion-viewer",
            "--degree",
            "2",
            "--method",
            "polar",
            "--weights",
            "1,2,3,4",
            "--resolution",
            "500",
            "--show",
            "data,polar",
            "--size",
            "640x480",
            "--up",
            "-y",
            "--overlay",
            "estimate.txt",
            "poses.txt",
        ])
        .unwrap();
        let mut s = Settings::default();
        args.apply(&mut s);
        let d = &s.design;
        assert_eq!(d.curve.degree, Some(2));
        assert_eq!(s.bspline_method(), Method::Polar);
        assert_eq!(s.playback, MotionKind::Polar);
        assert_eq!(d.control.weights, Some(Weights(vec![1.0, 2.0, 3.0, 4.0])));
        // what is given replaces the saved options; the rest stay
        let mut saved = Settings::default();
        saved.design.curve.degree = Some(4);
        saved.design.fit.ctrl = Some(7);
        Args::try_parse_from(["motion-viewer", "--degree", "2"])
            .unwrap()
            .apply(&mut saved);
        assert_eq!(
            (saved.design.curve.degree, saved.design.fit.ctrl),
            (Some(2), Some(7))
        );
        assert_eq!(s.resolution, Some(500));
        assert_eq!(s.layers, Layers::only(&[Layer::Data, Layer::Polar]));
        assert_eq!(args.size, Some([640, 480]));
        assert_eq!(s.up, UpAxis::MinusY);
        assert_eq!(args.file, Some(PathBuf::from("poses.txt")));
        assert_eq!(args.overlay, Some(PathBuf::from("estimate.txt")));
    }

    #[test]
    fn input_format_is_for_the_file() {
        let args =
            Args::try_parse_from(["motion-viewer", "--input-format", "kitti", "00.txt"]).unwrap();
        assert_eq!(
            args.file_format(),
            Some((PathBuf::from("00.txt"), InputFormat::Kitti))
        );
        let args = Args::try_parse_from(["motion-viewer", "--input-format", "tum"]).unwrap();
        assert_eq!(args.file_format(), None);
        let args = Args::try_parse_from(["motion-viewer", "00.txt"]).unwrap();
        assert_eq!(args.file_format(), None);
    }

    #[test]
    fn the_topic_is_for_the_file_in_the_window_and_the_screenshot() {
        let args = Args::try_parse_from([
            "motion-viewer",
            "--topic",
            "/vrpn/pose",
            "--input-format",
            "mcap",
            "run.mcap",
        ])
        .unwrap();
        assert_eq!(
            args.file_topic(),
            Some((PathBuf::from("run.mcap"), "/vrpn/pose".to_owned()))
        );
        let options = args.read_options();
        assert_eq!(options.topic.as_deref(), Some("/vrpn/pose"));
        assert_eq!(options.format, Some(InputFormat::Mcap));
        let args = Args::try_parse_from(["motion-viewer", "run.mcap"]).unwrap();
        assert_eq!((args.file_topic(), args.read_options().topic), (None, None));
    }

    #[test]
    fn the_overlay_topic_is_for_the_overlays_file() {
        let args = Args::try_parse_from([
            "motion-viewer",
            "--overlay",
            "estimate.mcap",
            "--overlay-topic",
            "/odom",
            "--topic",
            "/vrpn/pose",
            "truth.mcap",
        ])
        .unwrap();
        assert_eq!(
            args.overlay_file_topic(),
            Some((PathBuf::from("estimate.mcap"), "/odom".to_owned()))
        );
        assert_eq!(args.overlay_read_options().topic.as_deref(), Some("/odom"));
        // the file's topic stays the file's
        assert_eq!(args.read_options().topic.as_deref(), Some("/vrpn/pose"));
        let args = Args::try_parse_from(["motion-viewer", "--overlay", "e.mcap"]).unwrap();
        assert_eq!(args.overlay_file_topic(), None);
        assert_eq!(args.overlay_read_options().topic, None);
        let e = Args::try_parse_from(["motion-viewer", "--overlay-topic", "/odom"]).unwrap_err();
        assert!(e.to_string().contains("--overlay"), "{e}");
    }

    #[test]
    fn resolution_help_says_how_the_default_is_chosen() {
        use crate::app::state::{DEFAULT_RESOLUTION, FRAMES_PER_SPAN};
        use clap::CommandFactory;
        let cmd = Args::command();
        let help = cmd
            .get_arguments()
            .find(|a| a.get_id() == "resolution")
            .and_then(|a| a.get_help())
            .map(ToString::to_string)
            .unwrap_or_default();
        let says = format!("[default: {DEFAULT_RESOLUTION}, or {FRAMES_PER_SPAN} per knot span");
        assert!(help.contains(&says), "{help}");
    }

    #[test]
    fn knot_vectors_and_bad_values_are_reported_by_name() {
        let args = Args::try_parse_from(["motion-viewer", "--knots", "0,0,0,0,1,1,1,1"]).unwrap();
        let mut s = Settings::default();
        args.apply(&mut s);
        assert_eq!(
            s.design.curve.knots,
            Some(KnotPlacement::Given(vec![0., 0., 0., 0., 1., 1., 1., 1.]))
        );
        // the design options' own errors are motion-args' tests
        let e = Args::try_parse_from(["motion-viewer", "--show", "data,cheese"]).unwrap_err();
        assert!(e.to_string().contains("unknown layer"), "{e}");
        let e = Args::try_parse_from(["motion-viewer", "--size", "640"]).unwrap_err();
        assert!(e.to_string().contains("WxH"), "{e}");
    }
}
