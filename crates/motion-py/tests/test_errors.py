"""Bad input raises MotionError (a ValueError) saying what to change: never a
TypeError from the binding, never a PanicException."""

import numpy as np
import pytest

import rational_motion as rm

Q = np.array([[0, 0, 0, 1], [0, 0, 0.38, 0.92], [0, 0, 0.71, 0.71], [0.3, 0, 0, 0.95]])
T = np.array([[0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 1, 1.0]])


def matrices():
    return rm.Trajectory((Q, T)).matrices()


def raises(fn, *args, match=None, **kwargs):
    with pytest.raises(rm.MotionError, match=match) as e:
        fn(*args, **kwargs)
    assert isinstance(e.value, ValueError)
    return str(e.value)


def test_motion_error_is_a_value_error():
    assert issubclass(rm.MotionError, ValueError)


BAD_POSES = [
    ("shape (5, 3)", np.zeros((5, 3)), r"shape \(N, 4, 4\), got shape \(5, 3\)"),
    ("shape (4, 4)", np.eye(4), r"got shape \(4, 4\)"),
    ("shape (2, 3, 3)", np.zeros((2, 3, 3)), r"got shape \(2, 3, 3\)"),
    ("empty (0, 4, 4)", np.zeros((0, 4, 4)), "0 poses given"),
    ("one pose", np.eye(4)[None], "1 pose given"),
    ("NaN", np.full((3, 4, 4), np.nan), r"poses\[0\]: the matrix holds a NaN"),
    ("inf translation", np.where(np.arange(16).reshape(4, 4) == 3, np.inf, np.eye(4))[None].repeat(3, 0), "NaN or infinite"),
    ("not a rotation", np.diag([2.0, 1, 1, 1])[None].repeat(3, 0), "not a rotation"),
    ("bottom row", np.zeros((3, 4, 4), dtype=np.int32), "bottom row"),
    ("strings", "abc", "expected an array of numbers"),
    ("ragged lists", [[1, 2], [3]], "expected an array of numbers"),
    ("None inside", [None, None], "poses"),
    ("dict", {"a": 1}, "poses"),
    ("object array", np.array([object(), object()]), "poses"),
    ("complex", np.zeros((3, 4, 4), dtype=complex), "poses"),
]


@pytest.mark.parametrize("what,poses,match", BAD_POSES, ids=[b[0] for b in BAD_POSES])
@pytest.mark.parametrize("job", [rm.fit, rm.bspline, rm.Trajectory])
def test_bad_poses(job, what, poses, match):
    if job is rm.Trajectory and what in ("empty (0, 4, 4)", "one pose"):
        assert len(rm.Trajectory(poses)) == len(poses)  # a trajectory may be short
        return
    raises(job, poses, match=match)


BAD_PAIRS = [
    ((np.zeros((4, 3)), T), r"quaternions: expected an array of shape \(N, 4\), got shape \(4, 3\)"),
    ((Q, T[:3]), "4 quaternions but 3 translations"),
    ((np.zeros((4, 4)), T), "pose 0: the rotation quaternion has norm 0"),
    ((np.where(Q == 1, np.nan, Q), T), "pose 0: the rotation holds a NaN"),
    ((Q, T, T), "a tuple must be"),
    ((Q,), "a tuple must be"),
]


@pytest.mark.parametrize("pair,match", BAD_PAIRS)
def test_bad_quaternion_translation_pairs(pair, match):
    raises(rm.fit, pair, match=match)


def test_other_dtypes_and_layouts_are_read_not_refused():
    reference = rm.fit((Q, T)).sample(10)
    # float32, int, lists, Fortran order, strided views, big-endian: the same numbers
    np.testing.assert_array_equal(rm.fit((Q.tolist(), T.tolist())).sample(10), reference)
    np.testing.assert_array_equal(rm.fit((np.asfortranarray(Q), T.astype(np.int64))).sample(10), reference)
    np.testing.assert_array_equal(rm.fit((Q.astype(">f8"), T)).sample(10), reference)
    wide = np.zeros((4, 8))
    wide[:, ::2] = Q
    assert not wide[:, ::2].flags.c_contiguous
    np.testing.assert_array_equal(rm.fit((wide[:, ::2], T)).sample(10), reference)
    m = matrices()
    reversed_twice = m[::-1][::-1]
    np.testing.assert_array_equal(rm.fit(np.asfortranarray(m)).sample(5), rm.fit(m).sample(5))
    np.testing.assert_array_equal(rm.fit(reversed_twice).sample(5), rm.fit(m).sample(5))
    np.testing.assert_array_equal(rm.fit(m.astype(np.float32).astype(np.float64)).params, rm.fit(m.astype(np.float32)).params)


BAD_OPTIONS = [
    ({"degree": 9}, "degree: degree 9 is out of range"),
    ({"degree": 0}, "degree: degree 0 is out of range"),
    ({"ctrl": 1}, "ctrl: "),
    ({"ctrl": 99}, "ctrl: "),
    ({"method": "euler"}, "method: "),
    ({"params": "arc"}, "params: "),
    ({"knots": "0,x"}, "knots: knot 1 is `x`"),
    ({"knots": [0, 1]}, "knots: "),
    ({"knots": [[0, 1]]}, r"knots: expected a number or a 1-D array"),
    ({"knots": [0, 0, 0, 0, 0.5, 0.2, 1, 1, 1]}, "knots: "),
    ({"radius": 0.0}, "radius: "),
    ({"radius": float("nan")}, "radius: "),
    ({"tolerance": -1}, "tolerance: length tolerance `-1"),
    ({"tolerance": (0.1, float("nan"))}, "tolerance: angle tolerance"),
    ({"tolerance": (1, 2, 3)}, "tolerance: give T or"),
    ({"tolerance": 0.1, "ctrl": 3}, "tolerance: the tolerance chooses the number of control points"),
    ({"tolerance": 0.1, "smooth": 1.0}, "tolerance with smooth: "),
    ({"smooth": -1.0}, "smooth: "),
    ({"smooth": "lots"}, "smooth: "),
    ({"smooth": [1.0]}, "smooth: give a number"),
    ({"smooth": 1.0, "degree": 1}, "smooth: "),
    ({"params": "time"}, "params=\"time\": "),
    ({"times": [0, 1, 2]}, "times: 3 timestamps"),
    ({"times": [0, 1, float("nan"), 3]}, "times: pose 2: the timestamp holds a NaN"),
    ({"times": [0, 2, 1, 3]}, "times"),
    ({"times": "soon"}, "times: expected an array of numbers"),
]


@pytest.mark.parametrize("kwargs,match", BAD_OPTIONS, ids=[str(k) for k, _ in BAD_OPTIONS])
def test_bad_fit_options(kwargs, match):
    message = raises(rm.fit, (Q, T), **kwargs)
    assert message.startswith(match), message


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"weights": [1, 2]}, "weights: "),
        ({"weights": [1, -2, 1, 1]}, "weights: "),
        ({"weights": "1,a,1,1"}, "weights: "),
        ({"knots": "average"}, "knots: "),
        ({"degree": 4}, "degree: "),
    ],
)
def test_bad_bspline_options(kwargs, match):
    assert raises(rm.bspline, (Q, T), **kwargs).startswith(match)


def test_wrong_python_types_of_options_are_motion_errors_too():
    # a wrong type for an int or str option is PyO3's TypeError by design of the
    # language; what the binding converts itself (arrays, knots, weights) is ours
    for bad in [{"knots": object()}, {"tolerance": "x"}, {"weights": object()}]:
        job = rm.bspline if "weights" in bad else rm.fit
        raises(job, (Q, T), **bad)


def test_bad_sampling():
    m = rm.fit((Q, T))
    assert raises(m.sample, 0).startswith("resolution: ")
    raises(m.at, 1.5, match="1.5")
    raises(m.at, [0.5, float("nan")])
    raises(m.at, np.zeros((2, 2)), match=r"u: expected a number or a 1-D array, got shape \(2, 2\)")
    raises(m.velocities, 10, frame="up", match="frame: unknown frame `up`")
    raises(m.velocities, u=[0.1], times=[0.1], match="not both")
    raises(m.at_times, [0.0], match="times: the motion's parameters are not times")
    raises(m.imu, [0.0, 0.1], match="give duration")
    raises(m.imu, [0.0, 0.1], duration=-1.0)
    raises(m.imu, [0.0, 0.5], duration=1.0, gravity=[0, 0], match="gravity: give three")
    raises(m.imu, [0.0, 0.5], duration=1.0, noise=[1, 2], match="noise: give four")
    raises(m.imu, [0.0, 0.5], duration=1.0, noise=[1, -2, 0, 0], match="noise: ")
    raises(m.refine, [1.5], match="insert: ")
    raises(m.refine, [0.5] * 4, match="insert: ")
    raises(m.write, "x.tum", velocities=True, match="velocities: TUM output has no velocity columns")
    raises(m.write, "x.out", format="xml", match="format: unknown output format `xml`")


def test_timed_sampling_errors():
    m = rm.fit((Q, T), [10.0, 11, 12, 13])
    message = raises(m.at_times, [9.0, 10.5, 14.0], match=r"^times: ")
    assert "9" in message and "2 of 3" in message, message
    raises(m.at_times, [10.0, float("nan")], match="times: pose 1: the timestamp holds a NaN")
    raises(m.imu, [10.0, 11.0], duration=3.0, match="duration: ")
    raises(m.imu, [12.0, 11.0], noise=[1e-4, 1e-3, 0, 0])  # noise needs increasing times


def test_bad_files(tmp_path):
    raises(rm.read_poses, tmp_path / "missing.txt", match="missing.txt: cannot open")
    empty = tmp_path / "empty.txt"
    empty.write_text("")
    raises(rm.read_poses, empty, match="empty.txt: the input holds no poses")
    raises(rm.read_poses, empty, format="yaml", match="format: ")
    binary = tmp_path / "x.bin"
    binary.write_bytes(b"\x00\x01\x02")
    raises(rm.read_poses, binary, match="not text")
    raises(rm.Motion.from_json, "{", match="motion JSON")
    raises(rm.Motion.from_json, '{"version": 99}', match="motion JSON")
    raises(rm.write_poses, tmp_path / "x.tum", (Q, T), [1.0, 2, 3, 4], format="yaml", match="format: ")
    raises(rm.write_poses, tmp_path / "nodir" / "x.txt", (Q, T), match="nodir")
    assert not (tmp_path / "x.tum").exists()
