"""Frames at equal arc length, glTF and USD cameras, and their errors (issue #23)."""

import base64
import json

import numpy as np
import pytest

import rational_motion as rm
from conftest import helix


@pytest.fixture(scope="module")
def motion():
    # a helix fit whose speed in u varies: uniform frames are not at constant speed
    q, t, times = helix(60)
    return rm.fit((q, t), times, ctrl=20, params="chord")


def csv_u(path):
    """The first column (u) of a CSV the writer wrote."""
    lines = path.read_text().splitlines()
    assert lines[0].startswith("u,")
    return np.array([float(line.split(",")[0]) for line in lines[1:]])


def path_length(m, a, b, n=2000):
    """The length of the body origin's path from u = a to b, by n chords."""
    p = m.at(np.linspace(a, b, n + 1))[:, :3, 3]
    return np.linalg.norm(np.diff(p, axis=0), axis=1).sum()


def test_arc_spacing_gives_equal_path_length_steps(motion, tmp_path):
    motion.write(tmp_path / "arc.csv", resolution=40, spacing="arc")
    us = csv_u(tmp_path / "arc.csv")
    assert len(us) == 41 and us[0] == 0.0 and us[-1] == 1.0
    steps = np.array([path_length(motion, a, b) for a, b in zip(us[:-1], us[1:])])
    assert np.ptp(steps) / steps.max() < 1e-6, steps
    # the uniform frames are not: the measurement tells them apart
    uniform = np.linspace(0.0, 1.0, 41)
    unequal = np.array([path_length(motion, a, b) for a, b in zip(uniform[:-1], uniform[1:])])
    assert np.ptp(unequal) / unequal.max() > 1e-2
    # sample, the derivatives and the JSON take the same frames
    arc = motion.sample(40, spacing="arc")
    np.testing.assert_allclose(arc, motion.at(us), atol=1e-12)
    np.testing.assert_allclose(
        motion.velocities(40, spacing="arc"), motion.velocities(u=us), atol=1e-12
    )
    np.testing.assert_allclose(
        motion.accelerations(40, spacing="arc"), motion.accelerations(u=us), atol=1e-9
    )
    frames = json.loads(motion.to_json(40, spacing="arc"))["frames"]
    np.testing.assert_allclose([f["u"] for f in frames], us, atol=1e-15)
    np.testing.assert_array_equal(motion.sample(40, spacing="uniform"), motion.sample(40))


def accessor(doc, buffer, index):
    """The floats of accessor `index` of a glTF document, one row per element."""
    a = doc["accessors"][index]
    view = doc["bufferViews"][a["bufferView"]]
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[a["type"]]
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    values = np.frombuffer(buffer, dtype="<f4", count=a["count"] * width, offset=start)
    return values.reshape(a["count"], width).astype(float)


def rotation(q):
    """The rotation matrix of a unit quaternion x, y, z, w."""
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def animation(path):
    """The camera, key times, translations and rotations of a one-motion glTF file."""
    doc = json.loads(path.read_text())
    uri = doc["buffers"][0]["uri"]
    buffer = base64.b64decode(uri.split(",", 1)[1])
    channels = doc["animations"][0]["channels"]
    samplers = doc["animations"][0]["samplers"]
    out = {}
    for c in channels:
        s = samplers[c["sampler"]]
        out["times"] = accessor(doc, buffer, s["input"])[:, 0]
        out[c["target"]["path"]] = accessor(doc, buffer, s["output"])
        out["node"] = doc["nodes"][c["target"]["node"]]
    return doc, out


# z up in the world is y up in glTF: (x, y, z) -> (x, z, -y)
C = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])


@pytest.mark.parametrize("camera", ["opencv", "opengl"])
def test_gltf_camera_is_c_r_k(motion, tmp_path, camera):
    path = tmp_path / "camera.gltf"
    motion.write(path, resolution=12, camera=camera, fov=35.0, duration=3.0)
    doc, keys = animation(path)
    assert doc["cameras"][0]["perspective"]["yfov"] == pytest.approx(np.radians(35.0))
    assert keys["node"]["camera"] == 0
    np.testing.assert_allclose(keys["times"], np.linspace(0.0, 3.0, 13), atol=1e-6)
    frames = motion.sample(12)
    k = np.diag([1.0, -1.0, -1.0]) if camera == "opencv" else np.eye(3)
    for z, frame in enumerate(frames):
        want = C @ frame[:3, :3] @ k
        np.testing.assert_allclose(rotation(keys["rotation"][z]), want, atol=2e-6)
        np.testing.assert_allclose(keys["translation"][z], C @ frame[:3, 3], atol=2e-5)


def test_gltf_keys_at_equal_arc_length_are_at_constant_speed(motion, tmp_path):
    path = tmp_path / "arc.gltf"
    motion.write(path, resolution=12, spacing="arc")
    _, keys = animation(path)
    arc = motion.sample(12, spacing="arc")
    np.testing.assert_allclose(keys["translation"], arc[:, :3, 3] @ C.T, atol=2e-5)
    np.testing.assert_allclose(np.diff(keys["times"]), 5.0 / 12, atol=1e-6)


def test_usd_holds_a_time_sample_per_frame_and_the_camera(motion, tmp_path):
    path = tmp_path / "m.usda"
    motion.write(path, resolution=10)
    text = path.read_text()
    assert text.startswith("#usda 1.0")
    assert 'upAxis = "Z"' in text
    start = text.index("xformOp:transform.timeSamples = {")
    body = text[start : text.index("\n        }", start)].splitlines()[1:]
    assert [line.split(":")[0].strip() for line in body] == [str(k) for k in range(11)]
    # the last sample is the last frame, row by row with the translation last
    last = np.array(json.loads(body[-1].split(": ", 1)[1].rstrip(",").replace("(", "[").replace(")", "]")))
    np.testing.assert_allclose(last, motion.sample(10)[-1].T, atol=1e-12)
    assert "def Camera" not in text
    motion.write(tmp_path / "cam.usda", resolution=10, camera="opengl")
    assert 'def Camera "camera"' in (tmp_path / "cam.usda").read_text()


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda m, p: m.sample(5, spacing="arcs"), "spacing: unknown spacing `arcs`: choose uniform or arc"),
        (lambda m, p: m.velocities(5, spacing="even"), "spacing: unknown spacing"),
        (lambda m, p: m.velocities(u=[0.5], spacing="arc"), "spacing: spaces the frames of a resolution"),
        (lambda m, p: m.write(p / "x.glb", camera="opencv", fov=180.0), "fov: the field of view 180"),
        (lambda m, p: m.write(p / "x.glb", camera="opencv", fov=0.0), "fov: the field of view 0"),
        (lambda m, p: m.write(p / "x.usda", camera="opencv", fov=-5.0), "fov: the field of view -5"),
        (lambda m, p: m.write(p / "x.glb", fov=40.0), "fov: is the camera's field of view"),
        (lambda m, p: m.write(p / "x.glb", camera="pinhole"), "camera: unknown camera `pinhole`"),
        (lambda m, p: m.write(p / "x.csv", camera="opencv"), "camera: csv output has no camera"),
        (lambda m, p: m.write(p / "x.glb", duration=0.0), "duration:"),
    ],
)
def test_bad_spacing_camera_and_fov_say_which_argument(motion, tmp_path, call, message):
    with pytest.raises(rm.MotionError, match=None) as e:
        call(motion, tmp_path)
    assert str(e.value).startswith(message), str(e.value)
    assert not any(tmp_path.iterdir()), "nothing is written"


def test_a_motion_that_stands_still_has_no_arc_length():
    still = rm.bspline((np.array([[0, 0, 0, 1.0]] * 4), np.zeros((4, 3))), degree=2)
    with pytest.raises(rm.MotionError) as e:
        still.sample(5, spacing="arc")
    assert str(e.value).startswith('spacing="arc": the motion neither moves nor turns'), str(e.value)
    assert still.sample(5).shape == (6, 4, 4)
