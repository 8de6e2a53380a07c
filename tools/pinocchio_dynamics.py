#!/usr/bin/env python3
"""Pinocchio's controller quantities at the states of every robot fixture (issue 17):
for each `tests/fixtures/<robot>.json`, at each of its states (q, v, tau):
`crba` (the joint-space inertia matrix, symmetrised), `computeGeneralizedGravity`,
`nonLinearEffects`, `computeCoriolisMatrix`, `aba(q, v, tau)` (null where M is singular)
and the LOCAL `computeFrameJacobian` of the fixture's last frame and of its tip frame;
written to `tests/fixtures/dynamics/<robot>.json`.

    pip install pin==4.1.0 numpy
    python3 tools/pinocchio_dynamics.py tests/fixtures
"""
import hashlib, json, os, sys
import numpy as np
import pinocchio as pin

root = sys.argv[1]
out_dir = os.path.join(root, "dynamics")
os.makedirs(out_dir, exist_ok=True)
for name in sorted(os.listdir(root)):
    if not name.endswith(".json"):
        continue
    fx = json.load(open(os.path.join(root, name)))
    if "states" not in fx or "urdf" not in fx:
        continue
    urdf = os.path.join(root, fx["urdf"])
    ff = fx["conventions"]["root"] == "free_flyer"
    m = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer()) if ff else pin.buildModelFromUrdf(urdf)
    d = m.createData()
    states = []
    for s in fx["states"]:
        q, v, tau = (np.array(s[k]) for k in ("q", "v", "tau"))
        M = pin.crba(m, d, q)
        M = np.triu(M) + np.triu(M, 1).T
        acc = pin.aba(m, d, q, v, tau)
        # A body without inertia on a moving joint (the TX40's link_6) makes M singular:
        # aba is NaN there, written as null.
        states.append(dict(
            mass_matrix=M.tolist(),
            gravity=pin.computeGeneralizedGravity(m, d, q).tolist(),
            nonlinear_effects=pin.nonLinearEffects(m, d, q, v).tolist(),
            aba=acc.tolist() if np.all(np.isfinite(acc)) else None,
            coriolis_matrix=pin.computeCoriolisMatrix(m, d, q, v).tolist(),
            last_frame_jacobian_local=pin.computeFrameJacobian(
                m, d, q, fx["last_frame"]["index"], pin.LOCAL).tolist(),
            tip_frame_jacobian_local=pin.computeFrameJacobian(
                m, d, q, fx["tip_frame"]["index"], pin.LOCAL).tolist(),
        ))
    out = dict(generator="tools/pinocchio_dynamics.py", pinocchio_version=pin.__version__,
               fixture=name, urdf=fx["urdf"],
               urdf_sha256=hashlib.sha256(open(urdf, "rb").read()).hexdigest(),
               what="per state of the fixture: crba (symmetrised), computeGeneralizedGravity, "
                    "nonLinearEffects, aba(q, v, tau), computeCoriolisMatrix, computeFrameJacobian "
                    "(LOCAL, rows [v; w]) of the fixture's last_frame and tip_frame",
               states=states)
    json.dump(out, open(os.path.join(out_dir, name), "w"))
    print(name, len(states), "states")
