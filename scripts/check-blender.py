"""Blender's view of motion-cli's glTF and USD exports (run by scripts/check-blender).

Usage: check-blender.py WORK [--break]

WORK holds what scripts/check-blender wrote: frames.csv (the fit's frames, u and the 4x4
matrix row by row), axes.glb, opencv.glb and opengl.glb (--camera, --fov 35), axes.usda
and opencv.usda, all of the same fit at the same 33 frames over 4 seconds (the poses' own
times). Each file is imported into an empty scene of Blender (bpy, in background) and, at
every animation key, the object's matrix_world compared with the frame M (docs/math.md
§17): the cameras of opencv.glb and opencv.usda at M diag(1, -1, -1), looking along the
body's +z, that of opengl.glb at M looking along -z, each with a vertical field of view
of 35 degrees, the axes body of axes.glb and the Xforms of the USD files at M. `--break`
expects M for the opencv cameras: the check must then fail (it shows that it can).
"""

import csv
import math
import os
import pathlib
import sys
import tempfile

import bpy
from bpy_extras import anim_utils
from mathutils import Matrix, Vector

# Blender keeps floats (and glTF stores them): 1e-5 for entries of size up to 4
TOLERANCE = 1e-5
FOV_DEGREES = 35.0
SECONDS = 4.0

work = pathlib.Path(sys.argv[1])
broken = "--break" in sys.argv[2:]
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
    return condition


with open(work / "frames.csv") as f:
    rows = list(csv.reader(f))
header, rows = rows[0], rows[1:]
if header[:2] != ["u", "m00"]:
    sys.exit(f"check-blender: {work / 'frames.csv'}: unexpected header {header[:3]}")
us = [float(r[0]) for r in rows]
frames = [Matrix([[float(v) for v in r[1 + 4 * i : 5 + 4 * i]] for i in range(4)]) for r in rows]
FLIP = Matrix.Diagonal((1.0, -1.0, -1.0, 1.0))


def empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    return bpy.context.scene


def importing(name, operator, path):
    """Runs an import operator with its progress lines held back (shown if it fails)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile() as log:
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
        try:
            result = operator(filepath=str(path))
        except RuntimeError as e:
            result = {str(e)}
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
        ok = check(result == {"FINISHED"}, f"{name}: the import gave {result}")
        if not ok:
            log.seek(0)
            sys.stderr.write(log.read().decode(errors="replace"))
    return ok


def at_frame(scene, frame):
    whole = math.floor(frame)
    scene.frame_set(whole, subframe=frame - whole)


def matrix_error(a, b):
    """The largest difference of the rotation entries, and of the translations."""
    rot = max(abs(a[i][j] - b[i][j]) for i in range(3) for j in range(3))
    trans = max(abs(a[i][3] - b[i][3]) for i in range(3))
    bottom = max(abs(a[3][j] - b[3][j]) for j in range(4))
    return max(rot, bottom), trans


def key_frames(name, obj):
    """The frames of obj's animation keys, checked to be one per row at u * 4 s."""
    ad = obj.animation_data
    if not check(ad is not None and ad.action is not None, f"{name}: {obj.name} has no action"):
        return []
    bag = anim_utils.action_get_channelbag_for_slot(ad.action, ad.action_slot)
    curves = {(c.data_path, c.array_index): c for c in bag.fcurves}
    wanted = [("location", i) for i in range(3)] + [("rotation_quaternion", i) for i in range(4)]
    missing = [w for w in wanted if w not in curves]
    if not check(not missing, f"{name}: no fcurves {missing} (has {sorted(curves)})"):
        return []
    fps = bpy.context.scene.render.fps / bpy.context.scene.render.fps_base
    times = [[k.co[0] for k in curves[w].keyframe_points] for w in wanted]
    if not check(all(t == times[0] for t in times), f"{name}: the fcurves' keys differ"):
        return []
    keys = times[0]
    if not check(len(keys) == len(rows), f"{name}: {len(keys)} keys, {len(rows)} frames"):
        return []
    # glTF's key times are seconds; the importer puts them at seconds * fps
    worst = max(abs(k - u * SECONDS * fps) for k, u in zip(keys, us))
    check(worst < 1e-3, f"{name}: keys up to {worst} frames away from u * {SECONDS} s * {fps} fps")
    return keys


def compare(name, scene, obj, keys, want, direction=None):
    """obj.matrix_world at each key against want(k); direction: (local, world(k)) vectors."""
    worst_rot = worst_trans = worst_dir = 0.0
    worst_key = 0
    for k, frame in enumerate(keys):
        at_frame(scene, frame)
        got = obj.matrix_world
        rot, trans = matrix_error(got, want(k))
        if max(rot, trans) > max(worst_rot, worst_trans):
            worst_key = k
        worst_rot, worst_trans = max(worst_rot, rot), max(worst_trans, trans)
        if direction:
            local, world = direction
            seen = (got @ Vector((*local, 0.0))).xyz
            worst_dir = max(worst_dir, (seen - world(k)).length)
    check(
        worst_rot < TOLERANCE and worst_trans < TOLERANCE,
        f"{name}: matrix_world differs from the frames by {worst_rot:.2e} (rotation) and "
        f"{worst_trans:.2e} (translation), worst at key {worst_key} (u = {us[worst_key]})",
    )
    if direction:
        check(worst_dir < TOLERANCE, f"{name}: the view direction is off by up to {worst_dir:.2e}")
    return worst_rot, worst_trans, worst_dir


def body_z(k):
    return frames[k].to_3x3() @ Vector((0.0, 0.0, 1.0))


def camera_fov(name, cam, fit):
    """The vertical field of view Blender renders cam with, checked to be FOV_DEGREES.

    glTF's camera comes in fitted vertically (its yfov holds at any render aspect), USD's
    fitted horizontally to its aperture (vertical fov FOV_DEGREES at the aperture's
    aspect, the horizontal angle kept at any other)."""
    data = cam.data
    check(data.type == "PERSP", f"{name}: a {data.type} camera")
    check(data.sensor_fit == fit, f"{name}: sensor fit {data.sensor_fit}, wanted {fit}")
    angle = math.degrees(2.0 * math.atan(data.sensor_height / (2.0 * data.lens)))
    check(abs(angle - FOV_DEGREES) < 1e-5, f"{name}: lens and sensor give {angle} degrees")
    # the projection Blender renders with, at 16:9, or at the aperture's aspect
    aspect = 1.0 if fit == "VERTICAL" else data.sensor_width / data.sensor_height
    depsgraph = bpy.context.evaluated_depsgraph_get()
    x, y = (1920, 1080) if fit == "VERTICAL" else (1000, 1000)
    p = cam.calc_matrix_camera(depsgraph, x=x, y=y, scale_x=aspect, scale_y=1.0)
    fov = math.degrees(2.0 * math.atan(1.0 / p[1][1]))
    check(abs(fov - FOV_DEGREES) < 1e-5, f"{name}: Blender renders a vertical fov of {fov} degrees")
    if fit == "HORIZONTAL":
        # at 16:9 the horizontal angle stays, the vertical one shrinks
        p = cam.calc_matrix_camera(depsgraph, x=1920, y=1080)
        wide = math.degrees(2.0 * math.atan(1.0 / p[0][0]))
        want = math.degrees(2.0 * math.atan(aspect * math.tan(math.radians(FOV_DEGREES) / 2.0)))
        check(abs(wide - want) < 1e-5, f"{name}: at 16:9 a horizontal fov of {wide}, not {want}")
    return fov


def check_camera(convention):
    name = f"{convention}.glb"
    scene = empty_scene()
    end = scene.frame_end
    if not importing(name, bpy.ops.import_scene.gltf, work / name):
        return
    # what docs/cli.md tells Blender users: the importer sets no frame range
    check(scene.frame_end == end, f"{name}: the import moved the end frame to {scene.frame_end}")
    cameras = [o for o in scene.objects if o.type == "CAMERA"]
    if not check(len(cameras) == 1, f"{name}: {len(cameras)} camera objects, wanted one"):
        return
    cam = cameras[0]
    # the importer makes the node itself the camera object: no parent, no correction child
    check(cam.parent is None and not cam.children, f"{name}: the camera has a parent or children")
    keys = key_frames(name, cam)
    if not keys:
        return
    flipped = convention == "opencv" and not broken
    if flipped:
        want = lambda k: frames[k] @ FLIP
        # the camera looks along its local -z: the body's +z
        direction = ((0.0, 0.0, -1.0), body_z)
    else:
        want = lambda k: frames[k]
        direction = ((0.0, 0.0, -1.0), lambda k: -body_z(k))
    rot, trans, view = compare(name, scene, cam, keys, want, direction)
    fov = camera_fov(name, cam, "VERTICAL")
    print(
        f"check-blender: {name}: camera {cam.name!r}, {len(keys)} keys, matrix_world within "
        f"{rot:.1e} (rotation) and {trans:.1e} (translation) of "
        f"{'M diag(1, -1, -1)' if flipped else 'M'}, view direction within "
        f"{view:.1e}, vertical fov {fov:.6f} degrees"
    )


def check_axes_gltf():
    name = "axes.glb"
    scene = empty_scene()
    if not importing(name, bpy.ops.import_scene.gltf, work / name):
        return
    animated = [o for o in scene.objects if o.animation_data and o.animation_data.action]
    if not check(len(animated) == 1, f"{name}: {len(animated)} animated objects, wanted one"):
        return
    body = animated[0]
    check(body.type == "MESH", f"{name}: the body is a {body.type}")
    keys = key_frames(name, body)
    if keys:
        rot, trans, _ = compare(name, scene, body, keys, lambda k: frames[k])
        print(
            f"check-blender: {name}: body {body.name!r}, {len(keys)} keys, matrix_world within "
            f"{rot:.1e} (rotation) and {trans:.1e} (translation) of M"
        )


def check_usd(convention=None):
    name = f"{convention or 'axes'}.usda"
    scene = empty_scene()
    if not importing(name, bpy.ops.wm.usd_import, work / name):
        return
    # the Xform is an empty under the Scope's, its samples read by a Transform Cache
    # constraint: time code k is frame k
    xforms = [o for o in scene.objects if any(c.type == "TRANSFORM_CACHE" for c in o.constraints)]
    if not check(len(xforms) == 1, f"{name}: {len(xforms)} objects with a Transform Cache"):
        return
    xform = xforms[0]
    check(
        (scene.frame_start, scene.frame_end) == (0, len(rows) - 1),
        f"{name}: scene frames {scene.frame_start}..{scene.frame_end}",
    )
    keys = list(range(len(rows)))
    rot, trans, _ = compare(name, scene, xform, keys, lambda k: frames[k])
    line = (
        f"check-blender: {name}: Xform {xform.name!r} (under "
        f"{xform.parent.name if xform.parent else None!r}), frames 0..{keys[-1]}, "
        f"matrix_world within {rot:.1e} (rotation) and {trans:.1e} (translation) of M"
    )
    cameras = [o for o in scene.objects if o.type == "CAMERA"]
    if not check(len(cameras) == (1 if convention else 0), f"{name}: {len(cameras)} cameras"):
        return
    if convention:
        # USD's Camera prim is a child of the Xform, turned half about x for opencv
        cam = cameras[0]
        check(cam.parent == xform, f"{name}: the camera's parent is {cam.parent}, not the Xform")
        flipped = convention == "opencv" and not broken
        want = (lambda k: frames[k] @ FLIP) if flipped else (lambda k: frames[k])
        sign = 1.0 if flipped else -1.0
        direction = ((0.0, 0.0, -1.0), lambda k: sign * body_z(k))
        rot, trans, view = compare(name, scene, cam, keys, want, direction)
        fov = camera_fov(name, cam, "HORIZONTAL")
        line += (
            f"; camera {cam.name!r} within {rot:.1e} and {trans:.1e} of "
            f"{'M diag(1, -1, -1)' if flipped else 'M'}, view direction within "
            f"{view:.1e}, vertical fov {fov:.6f} degrees"
        )
    print(line)


check_camera("opencv")
check_camera("opengl")
check_axes_gltf()
check_usd()
check_usd("opencv")

if failures:
    print("check-blender: FAILED:\n  " + "\n  ".join(failures), file=sys.stderr)
    sys.exit(1)
print("check-blender: ok")
