"""Prints the evo numbers of evo_reference.rs (run in a virtual environment with
`pip install 'evo==1.38.*'`: python evo_reference.py > table.txt).

The trajectory is testdata::evo_trajectory(40) of the Rust tests, built here with numpy
and scipy; evo's own functions compute every number.
"""
import contextlib
import copy
import io
import logging

import numpy as np
from scipy.spatial.transform import Rotation

import evo
from evo.core import metrics, trajectory
from evo.core.units import Unit

logging.disable(logging.CRITICAL)


def pose(rv, t):
    m = np.eye(4)
    m[:3, :3] = Rotation.from_rotvec(rv).as_matrix()
    m[:3, 3] = t
    return m


def gen(n=40):
    gt, est = [], []
    S = pose([0.3, -0.2, 0.5], [1.0, -2.0, 0.5])
    s = 1.3
    for k in range(n):
        k = float(k)
        g = pose([0.1 * np.sin(0.5 * k), 0.2 * np.cos(0.3 * k), 0.15 * k],
                 [3 * np.cos(0.2 * k) + 0.4 * k, 2 * np.sin(0.3 * k), 0.05 * k * k / 10])
        d = pose([0.02 * np.sin(1.7 * k + 0.3), 0.015 * np.cos(2.3 * k), 0.01 * np.sin(0.9 * k + 1)],
                 [0.05 * np.sin(1.3 * k), 0.04 * np.cos(1.9 * k + 0.2), 0.03 * np.sin(2.9 * k)])
        e = g @ d
        e[:3, 3] *= s
        e = S @ e
        gt.append(g)
        est.append(e)
    return gt, est


gt, est = gen(40); n = 40; ts = np.arange(n) * 0.1
P = metrics.PoseRelation
rels = [('Trans', P.translation_part), ('Rot', P.rotation_part), ('Full', P.full_transformation),
        ('AngleDeg', P.rotation_angle_deg), ('AngleRad', P.rotation_angle_rad), ('Point', P.point_distance)]
def trajs(align):
    G = trajectory.PoseTrajectory3D(poses_se3=copy.deepcopy(gt), timestamps=ts)
    E = trajectory.PoseTrajectory3D(poses_se3=copy.deepcopy(est), timestamps=ts)
    if align == 'Se3': E.align(G)
    elif align == 'Sim3': E.align(G, correct_scale=True)
    elif align == 'Origin': E.align_origin(G)
    elif align == 'Se3First10': E.align(G, n=10)
    return G, E
def row(m):
    s = m.get_all_statistics()
    vals = [s['rmse'], s['mean'], s['median'], s['std'], s['min'], s['max'], s['sse']]
    return '[' + ', '.join(repr(float(v)) for v in vals) + f'], {len(m.error)}'
print(f'// evo {evo.__version__}')
print('const APE: &[(Relation, Align, [f64; 7], usize)] = &[')
for align in ['None', 'Se3', 'Sim3', 'Origin', 'Se3First10']:
    for name, rel in rels:
        G, E = trajs(align); m = metrics.APE(rel); m.process_data((G, E))
        print(f'    (Relation::{name}, Align::{align}, {row(m)}),')
print('];')
modes = [('Frames', 3.0, False, False), ('Frames', 3.0, True, False), ('Meters', 2.0, False, False),
         ('Meters', 2.0, False, True), ('Meters', 2.0, True, True), ('Degrees', 20.0, False, True),
         ('Degrees', 20.0, True, True), ('Radians', 0.3, False, True)]
units = {'Frames': Unit.frames, 'Meters': Unit.meters, 'Degrees': Unit.degrees, 'Radians': Unit.radians}
print('const RPE: &[(Relation, DeltaUnit, f64, bool, bool, Align, [f64; 7], usize)] = &[')
for align in ['None', 'Sim3']:
    for unit, delta, ap, from_gt in modes:
        for name, rel in rels:
            G, E = trajs(align)
            d = int(delta) if unit == 'Frames' else delta
            m = metrics.RPE(rel, d, units[unit], 0.1, ap, from_gt)
            with contextlib.redirect_stdout(io.StringIO()):  # evo's progress text
                m.process_data((G, E))
            print(f'    (Relation::{name}, DeltaUnit::{unit}, {delta!r}, {str(ap).lower()}, {str(from_gt).lower()}, Align::{align}, {row(m)}),')
print('];')
