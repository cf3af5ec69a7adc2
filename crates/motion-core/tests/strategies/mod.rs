//! Strategies of arbitrary inputs for the entry-point tests of motion-core and
//! motion-io (whose test includes this file): ordinary values, and the ones that break
//! code (NaN, infinities, huge counts).

// each test crate uses a part of them
#![allow(dead_code)]

use motion_core::bspline::Ends;
use motion_core::bspline::Smoothing;
use motion_core::design::{ControlOptions, FitOptions, KnotPlacement, Parametrization};
use motion_core::nalgebra::{UnitQuaternion, Vector3};
use motion_core::time::Timestamps;
use motion_core::{MAX_RESOLUTION, Method, Pose};
use proptest::prelude::*;

/// Timestamps from arbitrary floats, `None` where they cannot be times (NaN).
pub fn times(stamps: &Option<Vec<f64>>) -> Option<Timestamps> {
    stamps
        .clone()
        .and_then(|s| Timestamps::from_seconds(s).ok())
}

/// Any float: ordinary ones, and the ones that break code (NaN, infinities, huge,
/// tiny, negative zero).
pub fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0f64,
        1 => 0.0..=1.0f64,
        1 => any::<f64>(),
        1 => prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            -f64::MAX,
            1e300,
            f64::MIN_POSITIVE,
            -0.0,
            0.0,
            1.0,
        ]),
    ]
}

/// Any count: small ones around the degrees, and huge ones that overflow arithmetic
/// or allocation (never huge ones that would fit in memory and take long).
pub fn count() -> impl Strategy<Value = usize> {
    prop_oneof![
        6 => 0..12usize,
        1 => prop::sample::select(vec![usize::MAX, usize::MAX - 1, usize::MAX / 2, 1 << 60]),
    ]
}

pub fn degree() -> impl Strategy<Value = usize> {
    prop_oneof![4 => 0..6usize, 1 => prop::sample::select(vec![15, 16, 100, usize::MAX])]
}

/// A pose from moderate finite numbers (a zero quaternion becomes the identity).
pub fn tame_pose() -> impl Strategy<Value = Pose> {
    (
        prop::array::uniform4(-1.0..1.0f64),
        prop::array::uniform3(-5.0..5.0f64),
    )
        .prop_map(|(q, t)| Pose::try_from_xyzw(q, t).unwrap_or_else(|_| Pose::identity()))
}

/// A pose with any translation, NaN and infinities included (as `Pose::new` allows).
pub fn wild_pose() -> impl Strategy<Value = Pose> {
    (
        prop::array::uniform4(-1.0..1.0f64),
        prop::array::uniform3(wild()),
    )
        .prop_map(|(q, t)| {
            let rotation = UnitQuaternion::try_new(
                motion_core::nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]),
                1e-6,
            )
            .unwrap_or_else(UnitQuaternion::identity);
            Pose::new(rotation, Vector3::from(t))
        })
}

pub fn poses(pose: impl Strategy<Value = Pose>) -> impl Strategy<Value = Vec<Pose>> {
    prop::collection::vec(pose, 0..14)
}

pub fn any_poses() -> impl Strategy<Value = Vec<Pose>> {
    prop_oneof![poses(tame_pose()), poses(wild_pose())]
}

pub fn floats() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(wild(), 0..20)
}

/// Sorted parameters in `[0, 1]` from 0 to 1 most of the time, anything else sometimes.
pub fn params() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        prop::collection::vec(0.0..=1.0f64, 0..16).prop_map(|mut u| {
            u.sort_by(f64::total_cmp);
            if let Some(first) = u.first_mut() {
                *first = 0.0;
            }
            if let Some(last) = u.last_mut() {
                *last = 1.0;
            }
            u
        }),
        floats(),
    ]
}

pub fn placement() -> impl Strategy<Value = KnotPlacement> {
    prop_oneof![
        Just(KnotPlacement::Uniform),
        Just(KnotPlacement::Average),
        floats().prop_map(KnotPlacement::Given),
    ]
}

pub fn method() -> impl Strategy<Value = Method> {
    prop::sample::select(Method::ALL.to_vec())
}

pub fn parametrization() -> impl Strategy<Value = Parametrization> {
    prop::sample::select(Parametrization::ALL.to_vec())
}

/// Options that often work (so that results get checked), or anything.
pub fn fit_options() -> impl Strategy<Value = FitOptions> {
    let likely = (
        1..5usize,
        prop::option::of(2..14usize),
        method(),
        prop::sample::select(vec![Parametrization::Chord, Parametrization::Uniform]),
        prop::sample::select(vec![KnotPlacement::Average, KnotPlacement::Uniform]),
        any::<bool>(),
        any::<bool>(),
        Just(None),
        prop_oneof![
            2 => Just(None),
            1 => Just(Some(Smoothing::Auto)),
            1 => (0.0..1.0f64).prop_map(|l| Some(Smoothing::Fixed(l))),
        ],
    );
    let any = (
        degree(),
        prop::option::of(count()),
        method(),
        parametrization(),
        placement(),
        any::<bool>(),
        any::<bool>(),
        prop::option::of(wild()),
        prop::option::of(prop_oneof![
            Just(Smoothing::Auto),
            wild().prop_map(Smoothing::Fixed)
        ]),
    );
    // a quarter of them closed loops
    (
        prop_oneof![2 => likely, 1 => any],
        prop::bool::weighted(0.25),
    )
        .prop_map(
            |(
                (degree, control_points, method, params, knots, free, align, radius, smoothing),
                closed,
            )| {
                FitOptions {
                    closed,
                    degree,
                    control_points,
                    method,
                    params,
                    knots,
                    ends: if free { Ends::Free } else { Ends::Pinned },
                    align,
                    radius,
                    smoothing,
                }
            },
        )
}

/// Options that often work, or anything.
pub fn control_options() -> impl Strategy<Value = ControlOptions> {
    let likely = (
        1..5usize,
        method(),
        Just(KnotPlacement::Uniform),
        prop::option::of(prop::collection::vec(0.1..10.0f64, 0..14)),
        any::<bool>(),
        Just(None),
    );
    let any = (
        degree(),
        method(),
        placement(),
        prop::option::of(floats()),
        any::<bool>(),
        prop::option::of(wild()),
    );
    (
        prop_oneof![2 => likely, 1 => any],
        prop::bool::weighted(0.25),
    )
        .prop_map(
            |((degree, method, knots, weights, align, radius), closed)| ControlOptions {
                closed,
                degree,
                method,
                knots,
                weights,
                align,
                radius,
            },
        )
}

pub fn resolution() -> impl Strategy<Value = usize> {
    prop_oneof![
        6 => 0..40usize,
        1 => prop::sample::select(vec![MAX_RESOLUTION + 1, usize::MAX - 1, usize::MAX]),
    ]
}

/// Whether every input number is moderate, so that results must be finite.
pub fn tame(poses: &[Pose]) -> bool {
    poses
        .iter()
        .all(|p| p.translation().iter().all(|v| v.abs() <= 1e6))
}
