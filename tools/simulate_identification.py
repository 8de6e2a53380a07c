#!/usr/bin/env python3
"""Known-truth records for `figaroh identify`, simulated with Pinocchio (not with the
project's own dynamics): a sum-of-sines motion per joint, its exact velocities and
accelerations, and the joint torques

    tau = rnea(q, dq, ddq) + fv dq + fs sign(dq) + Ia ddq + off   (+ a coupled motor)

from Pinocchio's RNEA on the URDF. Writes, into the output folder:

  <name>_q.csv      positions (joint side, or motor side through the transmission)
  <name>_tau.csv    joint torques, or motor efforts y with tau = K^T y
  <name>.json       everything that generated them: URDF (path and SHA-256), seed,
                    sample period, duration, the motion's amplitudes / frequencies /
                    phases, the friction, rotor-inertia, offset and coupled-motor values,
                    the transmission, and Pinocchio's standard parameters of every body
                    (`[m, mc_x, mc_y, mc_z, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`, about the
                    joint origin, in the joint frame), Pinocchio's version.

No noise: the tests add seeded noise to the torques themselves.

    pip install pin numpy scipy
    python3 tools/simulate_identification.py tests/fixtures/identification_truth

The coupled wrist (`tx40_coupled`) is the transmission of
`models/staubli_tx40/identification.yaml`: `q_motor = K (q - offsets)` with
`K = diag(32, 32, 45, -48, 45, 32)` and `K[6][5] = 32` (motor 6 turns with joints 5
and 6), and motor 6's own torque `Iam6 w' + fvm6 w + fsm6 sign(w)`, `w = dq5 + dq6`
(joint units), reaching joints 5 and 6.
"""
import argparse, hashlib, json, os
import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)

# models/staubli_tx40/TX40_config.yaml (and identification.yaml)
TX40 = dict(
    fv=[8.05, 5.53, 1.97, 1.11, 1.86, 0.65],
    fs=[7.14, 8.26, 6.34, 2.48, 3.03, 0.282],
    Ia=[0.362, 0.362, 0.0988, 0.0313, 0.0468, 0.0105],
    off=[0.392, 1.37, 0.326, -0.102, -0.0288, 0.127],
)
TX40_COUPLED = dict(Iam6=0.00964, fvm6=0.616, fsm6=1.95)
TX40_RATIO = [32.0, 32.0, 45.0, -48.0, 45.0, 32.0]
TX40_POS_OFFSETS = [0.0, -np.pi / 2, np.pi / 2, 0.0, 0.0, 0.0]

# TIAGo torso + arm: invented values of the size of a small arm's (the shipped TIAGo
# files give none).
TIAGO = dict(
    fv=[50.0, 0.4, 0.4, 0.3, 0.3, 0.1, 0.1, 0.05],
    fs=[20.0, 0.8, 0.8, 0.6, 0.5, 0.2, 0.2, 0.1],
    Ia=[1.5, 0.05, 0.05, 0.03, 0.03, 0.01, 0.01, 0.005],
    off=[2.0, 0.1, -0.2, 0.05, 0.1, -0.03, 0.02, 0.01],
)
TIAGO_JOINTS = ["torso_lift_joint"] + [f"arm_{i}_joint" for i in range(1, 8)]

ROBOTS = {
    "tx40": dict(urdf="models/staubli_tx40/tx40_mdh_modified.urdf", joints=None,
                 values=TX40, coupled=None),
    "tx40_coupled": dict(urdf="models/staubli_tx40/tx40_mdh_modified.urdf", joints=None,
                         values=TX40, coupled=TX40_COUPLED),
    "tiago": dict(urdf="tests/fixtures/urdf/tiago_no_hand.urdf", joints=TIAGO_JOINTS,
                  values=TIAGO, coupled=None),
}


def motion(model, idx, rng, t, n_sines, f_band, fill):
    """Per joint `q = c + sum_k A_k sin(2 pi f_k t + p_k)`: centre mid-range (within
    +-pi), frequencies uniform in `f_band`, phases uniform, amplitudes random with
    `sum A_k` = `fill` of the half range and `sum A_k w_k` under half the velocity
    limit (so every position stays within the joint limits)."""
    coeffs, q, v, a = [], [], [], []
    for j in idx:
        lo = max(model.lowerPositionLimit[j], -np.pi)
        hi = min(model.upperPositionLimit[j], np.pi)
        c = 0.5 * (lo + hi)
        f = rng.uniform(*f_band, n_sines)
        p = rng.uniform(0.0, 2 * np.pi, n_sines)
        w = rng.uniform(0.5, 1.0, n_sines)
        amp = fill * 0.5 * (hi - lo) * w / w.sum()
        vmax = 0.5 * model.velocityLimit[j]
        speed = np.sum(amp * 2 * np.pi * f)
        if speed > vmax:
            amp *= vmax / speed
        ph = 2 * np.pi * np.outer(t, f) + p
        q.append(c + np.sin(ph) @ amp)
        v.append(np.cos(ph) @ (amp * 2 * np.pi * f))
        a.append(-np.sin(ph) @ (amp * (2 * np.pi * f) ** 2))
        coeffs.append(dict(centre=c, amplitudes=amp.tolist(), frequencies_hz=f.tolist(),
                           phases=p.tolist()))
    return coeffs, np.array(q).T, np.array(v).T, np.array(a).T


def write_csv(path, header, rows, fmt):
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(fmt % x for x in r) + "\n")


def simulate(name, out, seed, ts, duration, n_sines, f_band, fill, fmt):
    cfg = ROBOTS[name]
    urdf = os.path.join(REPO, cfg["urdf"])
    model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    names = cfg["joints"] or [model.names[j] for j in range(1, model.njoints)]
    jids = [model.getJointId(n) for n in names]
    idx_q = [model.joints[j].idx_q for j in jids]
    idx_v = [model.joints[j].idx_v for j in jids]
    rng = np.random.default_rng(seed)
    n = int(round(duration / ts))
    t = np.arange(n) * ts
    coeffs, qa, va, aa = motion(model, idx_q, rng, t, n_sines, f_band, fill)
    vals = {k: np.array(v) for k, v in cfg["values"].items()}
    q0 = pin.neutral(model)
    tau = np.empty_like(qa)
    for i in range(n):
        q = q0.copy()
        v = np.zeros(model.nv)
        a = np.zeros(model.nv)
        q[idx_q] = qa[i]
        v[idx_v] = va[i]
        a[idx_v] = aa[i]
        tau[i] = pin.rnea(model, data, q, v, a)[idx_v]
    tau += vals["fv"] * va + vals["fs"] * np.sign(va) + vals["Ia"] * aa + vals["off"]
    record = dict(
        generator="tools/simulate_identification.py", robot=name,
        pinocchio_version=pin.__version__, urdf=cfg["urdf"],
        urdf_sha256=hashlib.sha256(open(urdf, "rb").read()).hexdigest(),
        seed=seed, ts=ts, n_samples=n, n_sines=n_sines, frequency_band_hz=list(f_band),
        range_fill=fill, number_format=fmt, joints=names, motion=coeffs,
        fv=cfg["values"]["fv"], fs=cfg["values"]["fs"], Ia=cfg["values"]["Ia"],
        offset=cfg["values"]["off"],
        # Pinocchio's standard parameters of every body (joint order of the URDF model).
        bodies=[dict(joint=model.names[j],
                     params=model.inertias[j].toDynamicParameters().tolist())
                for j in range(1, model.njoints)],
        torque_rms=np.sqrt(np.mean(tau ** 2, axis=0)).tolist(),
    )
    qcols, ecols = names, names
    q_out, e_out = qa, tau
    if cfg["coupled"]:
        c = cfg["coupled"]
        w = va[:, 4] + va[:, 5]
        dw = aa[:, 4] + aa[:, 5]
        m6 = c["Iam6"] * dw + c["fvm6"] * w + c["fsm6"] * np.sign(w)
        tau[:, 4] += m6
        tau[:, 5] += m6
        k = np.diag(TX40_RATIO)
        k[5, 4] = 32.0
        q_out = (qa - np.array(TX40_POS_OFFSETS)) @ k.T
        e_out = np.linalg.solve(k.T, tau.T).T
        qcols = ecols = [f"Joint_{i}" for i in range(1, 7)]
        record.update(c, transmission=k.tolist(), position_offsets=TX40_POS_OFFSETS,
                      efforts="motor efforts y, tau = K^T y", positions="motor side")
        record["torque_rms"] = np.sqrt(np.mean(e_out ** 2, axis=0)).tolist()
    write_csv(os.path.join(out, f"{name}_q.csv"), qcols, q_out, fmt)
    write_csv(os.path.join(out, f"{name}_tau.csv"), ecols, e_out, fmt)
    json.dump(record, open(os.path.join(out, f"{name}.json"), "w"), indent=1)
    print(f"{name}: {n} samples, torque rms {np.round(record['torque_rms'], 3)}")


ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("out")
ap.add_argument("--robots", nargs="*", default=list(ROBOTS))
ap.add_argument("--seed", type=int, default=19)
ap.add_argument("--ts", type=float, default=0.002, help="sample period [s] (500 Hz)")
ap.add_argument("--duration", type=float, default=30.0, help="[s]")
ap.add_argument("--sines", type=int, default=5)
ap.add_argument("--band", type=float, nargs=2, default=[0.02, 0.2], help="[Hz]")
ap.add_argument("--fill", type=float, default=0.8, help="sum of amplitudes / half range")
ap.add_argument("--format", default="%.12e")
args = ap.parse_args()
os.makedirs(args.out, exist_ok=True)
for k, name in enumerate(args.robots):
    simulate(name, args.out, args.seed + k, args.ts, args.duration, args.sines,
             tuple(args.band), args.fill, args.format)
