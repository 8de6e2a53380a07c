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

Perturbed truth (`--perturb P`, records `<name>_perturbed`): the torques come from the
URDF's bodies perturbed, every body of a moving joint (the record's joints; the others
keep the URDF's), drawn from the record's generator right after the motion:

  mass          m (1 + u),  u uniform in [-P, P]
  centre of mass  c + s P r d,  d a uniform random unit vector, s uniform in [0, 1],
                r = |c| (or 0.05 m when |c| < 1e-9 m)
  inertia       about the CoM, principal moments l_i (1 + u_i), u_i uniform in [-P, P],
                principal axes turned by a rotation of random axis and angle uniform in
                [0, --max-rotation] (0.3 rad); the moments are redrawn until they are
                positive and l_a + l_b >= 1.05 l_c for every permutation (checked on
                the rotated matrix's eigenvalues)

The JSON's `bodies[*].params` are then the TRUTH (what generated the torques, as in
the other records), with `nominal` (the URDF's), `truth`, the factors and the truth's
mass, CoM and principal moments beside them.

    python3 tools/simulate_identification.py tests/fixtures/identification_truth \
        --robots ur10 tiago --perturb 0.3 --seed 23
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

# UR10: invented values as well (models/ur10's configuration gives none).
UR10 = dict(
    fv=[8.0, 8.0, 4.0, 1.0, 1.0, 0.5],
    fs=[6.0, 6.0, 4.0, 1.5, 1.5, 0.8],
    Ia=[0.5, 0.5, 0.3, 0.05, 0.05, 0.03],
    off=[0.5, -1.0, 0.3, 0.1, -0.05, 0.02],
)

ROBOTS = {
    "tx40": dict(urdf="models/staubli_tx40/tx40_mdh_modified.urdf", joints=None,
                 values=TX40, coupled=None),
    "tx40_coupled": dict(urdf="models/staubli_tx40/tx40_mdh_modified.urdf", joints=None,
                         values=TX40, coupled=TX40_COUPLED),
    "tiago": dict(urdf="tests/fixtures/urdf/tiago_no_hand.urdf", joints=TIAGO_JOINTS,
                  values=TIAGO, coupled=None),
    # only with --perturb (not among the default records)
    "ur10": dict(urdf="tests/fixtures/urdf/ur10_robot.urdf", joints=None,
                 values=UR10, coupled=None),
}
DEFAULT_ROBOTS = ["tx40", "tx40_coupled", "tiago"]
TRIANGLE_MARGIN = 1.05  # l_a + l_b >= 1.05 l_c for the perturbed principal moments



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


def unit(rng):
    d = rng.standard_normal(3)
    return d / np.linalg.norm(d)


def rotation(axis, angle):
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def triangle_ratio(moments):
    """min over the permutations of (l_a + l_b) / l_c."""
    l = np.sort(moments)
    return (l[0] + l[1]) / l[2]


def perturb_body(inertia, rng, frac, max_rot, max_tries=10000):
    """The body `inertia` (pin.Inertia) perturbed as the module's doc says; returns the
    new pin.Inertia and a description of the draws."""
    m0, c0, ic0 = inertia.mass, np.array(inertia.lever), np.array(inertia.inertia)
    u_m = rng.uniform(-frac, frac)
    d = unit(rng)
    s = rng.uniform(0.0, 1.0)
    norm_c = float(np.linalg.norm(c0))
    ref = norm_c if norm_c >= 1e-9 else 0.05
    shift = s * frac * ref * d
    axis = unit(rng)
    angle = rng.uniform(0.0, max_rot)
    lam0, vec0 = np.linalg.eigh(ic0)
    rot = rotation(axis, angle)
    for tries in range(1, max_tries + 1):
        u_i = rng.uniform(-frac, frac, 3)
        lam = lam0 * (1 + u_i)
        axes = rot @ vec0
        ic = axes @ np.diag(lam) @ axes.T
        ic = 0.5 * (ic + ic.T)
        ev = np.linalg.eigvalsh(ic)
        if ev[0] > 0 and triangle_ratio(ev) >= TRIANGLE_MARGIN:
            break
    else:
        raise SystemExit(f"no admissible inertia in {max_tries} draws")
    m = m0 * (1 + u_m)
    c = c0 + shift
    new = pin.Inertia(m, c, ic)
    info = dict(
        mass_factor=1 + u_m,
        com_shift=shift.tolist(), com_shift_norm=float(np.linalg.norm(shift)),
        com_shift_reference=ref, com_shift_fraction=s * frac,
        nominal_principal_moments=lam0.tolist(), nominal_principal_axes=vec0.tolist(),
        moment_factors=(1 + u_i).tolist(), moment_draws=tries,
        rotation_axis=axis.tolist(), rotation_angle=angle,
        nominal_mass=m0, nominal_com=c0.tolist(),
        nominal_triangle_ratio=float(triangle_ratio(lam0)),
        truth_mass=m, truth_com=c.tolist(),
        truth_principal_moments=ev.tolist(),
        truth_principal_axes=np.linalg.eigh(ic)[1].tolist(),
        truth_inertia_com=ic.tolist(),
        truth_triangle_ratio=float(triangle_ratio(ev)),
    )
    return new, info


def write_csv(path, header, rows, fmt):
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(fmt % x for x in r) + "\n")


def simulate(name, out, seed, ts, duration, n_sines, f_band, fill, fmt, perturb=None,
             max_rot=0.3):
    cfg = ROBOTS[name]
    robot = name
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
    nominal = model
    perturbation = {}
    if perturb is not None:
        # drawn after the motion, from the same generator, in the record's joint order
        model = pin.Model(nominal)
        for j in jids:
            model.inertias[j], perturbation[j] = perturb_body(
                nominal.inertias[j], rng, perturb, max_rot)
        data = model.createData()
        name = f"{name}_perturbed"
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
    if perturb is not None:
        record.update(
            base_robot=robot, perturbation=perturb, max_rotation_rad=max_rot,
            triangle_margin=TRIANGLE_MARGIN,
            truth="bodies[*].params (= truth) generated the torques: the URDF's bodies "
                  "(nominal) of the moving joints perturbed; other bodies are the URDF's",
        )
        for b, j in zip(record["bodies"], range(1, model.njoints)):
            b["nominal"] = nominal.inertias[j].toDynamicParameters().tolist()
            b["truth"] = b["params"]
            b["perturbed"] = j in perturbation
            b.update(perturbation.get(j, {}))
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
ap.add_argument("--robots", nargs="*", default=DEFAULT_ROBOTS, choices=list(ROBOTS))
ap.add_argument("--seed", type=int, default=19)
ap.add_argument("--ts", type=float, default=0.002, help="sample period [s] (500 Hz)")
ap.add_argument("--duration", type=float, default=30.0, help="[s]")
ap.add_argument("--sines", type=int, default=5)
ap.add_argument("--band", type=float, nargs=2, default=[0.02, 0.2], help="[Hz]")
ap.add_argument("--fill", type=float, default=0.8, help="sum of amplitudes / half range")
ap.add_argument("--format", default="%.12e")
ap.add_argument("--perturb", type=float, default=None, metavar="P",
                help="truth bodies = the URDF's perturbed by P (0.3: 30%%); records "
                     "<robot>_perturbed")
ap.add_argument("--max-rotation", type=float, default=0.3,
                help="with --perturb: largest turn of the principal axes [rad]")
args = ap.parse_args()
os.makedirs(args.out, exist_ok=True)
for k, name in enumerate(args.robots):
    simulate(name, args.out, args.seed + k, args.ts, args.duration, args.sines,
             tuple(args.band), args.fill, args.format, args.perturb, args.max_rotation)
