//! What can be shown: the data, the control polygon and the three motions, with
//! their colours (shared by the panel's swatches and the 3D view).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A gamma-space RGB colour, 0 to 1 per channel.
pub type Rgb = [f32; 3];

/// One of the things the panel turns on and off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Layer {
    /// The uploaded poses (yellow).
    Data,
    /// The control polygon of every shown motion.
    Polygon,
    /// The B-spline motion with the poses as control points.
    BSpline,
    /// Interpolation or approximation on dual quaternions (magenta).
    DualQuat,
    /// Interpolation or approximation through the polar decomposition (blue).
    Polar,
}

impl Layer {
    /// All layers, in panel order.
    pub const ALL: [Layer; 5] = [
        Layer::Data,
        Layer::Polygon,
        Layer::BSpline,
        Layer::DualQuat,
        Layer::Polar,
    ];

    /// The name used by `--show`.
    pub fn name(self) -> &'static str {
        match self {
            Layer::Data => "data",
            Layer::Polygon => "polygon",
            Layer::BSpline => "bspline",
            Layer::DualQuat => "dq",
            Layer::Polar => "polar",
        }
    }

    /// The colour in the view and on the panel's swatch.
    pub fn colour(self) -> Rgb {
        match self {
            Layer::Data => [1.0, 0.86, 0.1],
            Layer::Polygon => [0.78, 0.78, 0.8],
            Layer::BSpline => [0.1, 0.82, 0.5],
            Layer::DualQuat => [0.94, 0.1, 0.86],
            Layer::Polar => [0.16, 0.42, 1.0],
        }
    }
}

impl fmt::Display for Layer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Layer {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Layer::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| {
                format!("unknown layer `{s}`: choose data, polygon, bspline, dq or polar")
            })
    }
}

/// Which layers are shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default)]
pub struct Layers {
    /// The uploaded poses.
    pub data: bool,
    /// The control polygons.
    pub polygon: bool,
    /// The B-spline motion with the poses as control points.
    pub bspline: bool,
    /// The dual-quaternion fit.
    pub dq: bool,
    /// The polar-decomposition fit.
    pub polar: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Self {
            data: true,
            polygon: false,
            bspline: false,
            dq: true,
            polar: true,
        }
    }
}

impl Layers {
    /// Nothing shown.
    pub const NONE: Layers = Layers {
        data: false,
        polygon: false,
        bspline: false,
        dq: false,
        polar: false,
    };

    /// Exactly the layers listed.
    pub fn only(list: &[Layer]) -> Self {
        let mut layers = Self::NONE;
        for &l in list {
            *layers.get_mut(l) = true;
        }
        layers
    }

    /// Whether `layer` is shown.
    pub fn get(&self, layer: Layer) -> bool {
        match layer {
            Layer::Data => self.data,
            Layer::Polygon => self.polygon,
            Layer::BSpline => self.bspline,
            Layer::DualQuat => self.dq,
            Layer::Polar => self.polar,
        }
    }

    /// The flag of `layer`.
    pub fn get_mut(&mut self, layer: Layer) -> &mut bool {
        match layer {
            Layer::Data => &mut self.data,
            Layer::Polygon => &mut self.polygon,
            Layer::BSpline => &mut self.bspline,
            Layer::DualQuat => &mut self.dq,
            Layer::Polar => &mut self.polar,
        }
    }

    /// Whether motion `kind` is shown.
    pub fn motion(&self, kind: MotionKind) -> bool {
        self.get(kind.layer())
    }
}

/// The three motions the viewer computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum MotionKind {
    /// The poses as control points.
    BSpline,
    /// Fit on dual quaternions.
    #[default]
    DualQuat,
    /// Fit through the polar decomposition.
    Polar,
}

impl MotionKind {
    /// All of them, in panel order.
    pub const ALL: [MotionKind; 3] = [MotionKind::BSpline, MotionKind::DualQuat, MotionKind::Polar];

    /// Index into per-motion arrays.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Its image space: the fits' own, or `bspline_method` for the control-point motion.
    pub fn method(self, bspline_method: motion_core::Method) -> motion_core::Method {
        match self {
            MotionKind::BSpline => bspline_method,
            MotionKind::DualQuat => motion_core::Method::DualQuat,
            MotionKind::Polar => motion_core::Method::Polar,
        }
    }

    /// The layer that shows it.
    pub fn layer(self) -> Layer {
        match self {
            MotionKind::BSpline => Layer::BSpline,
            MotionKind::DualQuat => Layer::DualQuat,
            MotionKind::Polar => Layer::Polar,
        }
    }

    /// Its colour.
    pub fn colour(self) -> Rgb {
        self.layer().colour()
    }

    /// A short name for menus and file names.
    pub fn label(self) -> &'static str {
        match self {
            MotionKind::BSpline => "B-spline (control points)",
            MotionKind::DualQuat => "dual quaternion",
            MotionKind::Polar => "polar decomposition",
        }
    }

    /// The name used in file names: `bspline`, `dq`, `polar`.
    pub fn name(self) -> &'static str {
        self.layer().name()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_only_sets_exactly_the_list() {
        for l in Layer::ALL {
            assert_eq!(l.name().parse::<Layer>(), Ok(l));
        }
        assert!(
            "magenta"
                .parse::<Layer>()
                .unwrap_err()
                .contains("choose data")
        );
        let layers = Layers::only(&[Layer::Data, Layer::Polar]);
        assert!(layers.data && layers.polar && !layers.dq && !layers.bspline && !layers.polygon);
    }
}
