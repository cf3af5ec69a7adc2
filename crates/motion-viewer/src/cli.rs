//! The command line: the CLI's option names, plus the viewer's own
//! (`--screenshot`, `--size`, `--show`).

use std::path::PathBuf;

use clap::Parser;
use motion_args::DesignArgs;

use crate::app::state::Settings;
use crate::layers::{Layer, Layers};
use crate::render::UpAxis;

/// Design and inspect rational B-spline motions interactively.
///
/// With `--screenshot` one frame is rendered offscreen (no window, no display server)
/// and written as PNG; otherwise a window opens in the state the options describe.
#[derive(Debug, Clone, Default, Parser)]
#[command(name = "motion-viewer", version, about, long_about = None)]
pub struct Args {
    /// A pose file (seed, TUM, KITTI or JSON); the bundled four poses when left out.
    pub file: Option<PathBuf>,

    /// Render one frame to this PNG file and exit.
    #[arg(long, value_name = "OUT.png")]
    pub screenshot: Option<PathBuf>,

    /// Image (or window) size in pixels.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<[u32; 2]>,

    /// What to show: any of data, polygon, bspline, dq, polar.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub show: Option<Vec<Layer>>,

    /// Which world axis points up in the view: z, y, or -y (camera frames such as
    /// KITTI's) [default: z].
    #[arg(long, value_name = "z|y|-y", allow_hyphen_values = true)]
    pub up: Option<UpAxis>,

    /// The design options, as motion-cli spells them. `--method` chooses the image
    /// space of the control-point motion and the one played back (the fits are shown
    /// in both).
    #[command(flatten)]
    pub design: DesignArgs,

    /// Frames per motion, minus one [default: 100].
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
    /// Applies the options given to `settings`, leaving the rest as they are.
    pub fn apply(&self, settings: &mut Settings) {
        if let Some(show) = &self.show {
            settings.layers = Layers::only(show);
        }
        if let Some(up) = self.up {
            settings.up = up;
        }
        settings.apply_design(&self.design);
        if let Some(r) = self.resolution {
            settings.resolution = r;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion_core::Method;
    use motion_core::design::Parametrization;

    #[test]
    fn cli_spellings_parse_into_settings() {
        let args = Args::try_parse_from([
            "motion-viewer",
            "--degree",
            "2",
            "--ctrl",
            "3",
            "--method",
            "polar",
            "--params",
            "centripetal",
            "--knots",
            "uniform",
            "--free-ends",
            "--no-align",
            "--radius",
            "12.5",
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
            "poses.txt",
        ])
        .unwrap();
        let mut s = Settings::default();
        args.apply(&mut s);
        assert_eq!(s.degree, Some(2));
        assert_eq!(s.ctrl, Some(3));
        assert_eq!(s.bspline_method, Method::Polar);
        assert_eq!(s.params, Some(Parametrization::Centripetal));
        assert_eq!(s.knots, "uniform");
        assert!(s.free_ends && !s.align && s.manual_radius);
        assert_eq!(s.radius, 12.5);
        assert_eq!(s.weights, Some(vec![1.0, 2.0, 3.0, 4.0]));
        assert_eq!(s.resolution, 500);
        assert_eq!(s.layers, Layers::only(&[Layer::Data, Layer::Polar]));
        assert_eq!(args.size, Some([640, 480]));
        assert_eq!(s.up, UpAxis::MinusY);
        assert_eq!(args.file, Some(PathBuf::from("poses.txt")));
    }

    #[test]
    fn knot_vectors_and_bad_values_are_reported_by_name() {
        let args = Args::try_parse_from(["motion-viewer", "--knots", "0,0,0,0,1,1,1,1"]).unwrap();
        let mut s = Settings::default();
        args.apply(&mut s);
        assert_eq!(s.knots, "0,0,0,0,1,1,1,1");
        let e = Args::try_parse_from(["motion-viewer", "--method", "euler"]).unwrap_err();
        assert!(e.to_string().contains("dq, polar"), "{e}");
        let e = Args::try_parse_from(["motion-viewer", "--show", "data,cheese"]).unwrap_err();
        assert!(e.to_string().contains("unknown layer"), "{e}");
        let e = Args::try_parse_from(["motion-viewer", "--weights", "1,a"]).unwrap_err();
        assert!(e.to_string().contains("w1"), "{e}");
        let e = Args::try_parse_from(["motion-viewer", "--size", "640"]).unwrap_err();
        assert!(e.to_string().contains("WxH"), "{e}");
    }
}
