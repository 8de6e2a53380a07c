#!/usr/bin/env python3
"""Reference values of the force-plate wrench model (issue 15) from Pinocchio: for a
few samples (q, v, a) of the human record (`models/human/`), the free-flyer rows of
`computeJointTorqueRegressor` mapped to the world by the pelvis placement's dual
action (`f_w = R f`, `n_w = R n + p x R f`), and the nominal wrench `Y_w phi`
(`phi` = Pinocchio's `toDynamicParameters` of every body, joint order).

    pip install pin==4.1.0 numpy
    python3 tools/human_wrench_fixture.py tests/fixtures/human/human_wrench.json

The states are the record's configurations at a few rows with velocities and
accelerations drawn at random (seeded): the check is of the model, not of the
processing.
"""
import json, sys, hashlib, os
import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
urdf = os.path.join(REPO, "models/human/human.urdf")
m = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
d = m.createData()
X = np.loadtxt(os.path.join(REPO, "models/human/q_forces_30hz_filtered.csv"), delimiter=",", skiprows=1)
rng = np.random.default_rng(15)
phi = np.concatenate([m.inertias[j].toDynamicParameters() for j in range(1, m.njoints)])
samples = []
for row in [0, 700, 1400, 2100, 2690]:
    q = X[row, :43].copy()
    q[3:7] /= np.linalg.norm(q[3:7])
    v = rng.uniform(-1, 1, m.nv)
    a = rng.uniform(-3, 3, m.nv)
    Y = pin.computeJointTorqueRegressor(m, d, q, v, a)[:6]
    pin.forwardKinematics(m, d, q)
    M = d.oMi[1]
    R, p = M.rotation, M.translation
    Xs = np.zeros((6, 6)); Xs[:3, :3] = R; Xs[3:, 3:] = R; Xs[3:, :3] = pin.skew(p) @ R
    Yw = Xs @ Y
    samples.append(dict(row=row, q=q.tolist(), v=v.tolist(), a=a.tolist(),
                        regressor_world=Yw.tolist(), wrench_world=(Yw @ phi).tolist(),
                        rnea_root_local=pin.rnea(m, d, q, v, a)[:6].tolist()))
out = dict(generator="tools/human_wrench_fixture.py", pinocchio_version=pin.__version__,
           urdf="models/human/human.urdf",
           urdf_sha256=hashlib.sha256(open(urdf, "rb").read()).hexdigest(),
           columns="per body (joint order) Pinocchio's [m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]",
           rows="fx fy fz mx my mz in the world, moments about the world origin",
           samples=samples)
json.dump(out, open(sys.argv[1], "w"))
print(f"{len(samples)} samples, {Yw.shape[1]} columns")
