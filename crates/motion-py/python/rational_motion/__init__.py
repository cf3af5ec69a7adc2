"""Rational B-spline rigid-body motions, from numpy.

Fit poses (4x4 matrices, or quaternions and translations) with the options of
``motion-cli`` and get the same numbers: sampled matrices, velocities,
accelerations, synthetic IMU readings, the CLI's motion JSON; score an
estimated trajectory against a ground truth as ``motion-cli eval`` does.

>>> import numpy as np, rational_motion as rm
>>> q = np.array([[0, 0, 0, 1], [0, 0, 0.38, 0.92], [0, 0, 0.71, 0.71]])
>>> t = np.array([[0, 0, 0], [1, 0, 0], [2, 1, 0.0]])
>>> motion = rm.fit((q, t), degree=2)
>>> motion.sample(100).shape
(101, 4, 4)
>>> back = rm.Motion.from_json(motion.to_json())
>>> bool((back.sample(10) == motion.sample(10)).all())
True
"""

from ._rational_motion import (
    DEFAULT_DEGREE,
    DEFAULT_RESOLUTION,
    Motion,
    MotionError,
    Trajectory,
    bspline,
    evaluate,
    fit,
    read_poses,
    write_poses,
)

__all__ = [
    "DEFAULT_DEGREE",
    "DEFAULT_RESOLUTION",
    "Motion",
    "MotionError",
    "Trajectory",
    "bspline",
    "evaluate",
    "fit",
    "read_poses",
    "write_poses",
]
