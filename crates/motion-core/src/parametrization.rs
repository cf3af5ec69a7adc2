//! How data parameters are chosen: the names, shared by the fits and their errors.

use std::fmt;
use std::str::FromStr;

/// How data parameters `ubar_k` are chosen (docs/math.md §4).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Parametrization {
    /// Equally spaced: `d_k = 1`.
    Uniform,
    /// Chord length in SE(3): `d_k = sqrt(|t_k - t_(k-1)|^2 + (R theta_k)^2)`.
    #[default]
    Chord,
    /// The square root of the chord length.
    Centripetal,
    /// From the input's timestamps: `ubar_k = (tau_k - tau_0) / (tau_m - tau_0)`, the
    /// differences exact in the timestamps' unit ([`crate::time::TimeSpan::parameter`]).
    Time,
}

impl Parametrization {
    /// All of them, in display order.
    pub const ALL: [Parametrization; 4] =
        [Self::Uniform, Self::Chord, Self::Centripetal, Self::Time];

    /// The parameters used when none are given: [`Time`](Self::Time) when the input
    /// has timestamps, else [`Chord`](Self::Chord).
    ///
    /// ```
    /// use motion_core::design::Parametrization;
    /// assert_eq!(Parametrization::default_for(true), Parametrization::Time);
    /// assert_eq!(Parametrization::default_for(false), Parametrization::Chord);
    /// ```
    pub fn default_for(has_timestamps: bool) -> Self {
        if has_timestamps {
            Self::Time
        } else {
            Self::Chord
        }
    }

    /// The name used on command lines and in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Uniform => "uniform",
            Self::Chord => "chord",
            Self::Centripetal => "centripetal",
            Self::Time => "time",
        }
    }
}

impl fmt::Display for Parametrization {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Parametrization {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| {
                format!("unknown parameters `{s}`: choose uniform, chord, centripetal or time")
            })
    }
}
