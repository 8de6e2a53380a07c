#!/usr/bin/env python3
"""Known-truth records for `figaroh calibrate`, simulated with Pinocchio's forward
kinematics (not the project's): the UR10 seen by a camera measuring the full pose of
a marker on `wrist_3_link`, in the format of `models/ur10/calibration.csv`
(`x1 y1 z1 phix1 phiy1 phiz1` [m, rad: roll pitch yaw], then the joint angles).

Truth (calib_level `joint_offset`): the camera frame `B` and the marker `T` in
`wrist_3_link` (`[x y z roll pitch yaw]`, Pinocchio's `rpyToMatrix`) and joint offsets
`offsetRZ_<joint>` on the joints whose offset is identifiable from a full pose (the
first joint's is a rotation of `B`, the last one's of `T`: those two are 0). A
posture's recorded angles are `q`; the robot is at `q + offset`; the marker pose is
`B * oMf(wrist_3_link, q + offset) * T`, measured with Gaussian noise: `position_std`
[m] per axis, `orientation_std` [rad] as `R exp3(w)`, `w ~ N(0, std^2 I)`.

Writes `ur10_joint_offset.json` (the truth, noise, seeds, postures' seed, Pinocchio's
version) and `ur10_joint_offset_<k>.csv`: k = 0 noise-free, 1..5 noisy (seed k).

    pip install pin numpy
    python3 tools/simulate_calibration.py tests/fixtures/calibration_truth
"""
import argparse, hashlib, json, os
import numpy as np
import pinocchio as pin

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
URDF = "models/ur10/ur10_robot.urdf"
TOOL = "wrist_3_link"

ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("out")
ap.add_argument("--postures", type=int, default=60)
ap.add_argument("--seed", type=int, default=19)
ap.add_argument("--noise-seeds", type=int, default=5)
ap.add_argument("--position-std", type=float, default=2e-4)
ap.add_argument("--orientation-std", type=float, default=1e-3)
args = ap.parse_args()
os.makedirs(args.out, exist_ok=True)

model = pin.buildModelFromUrdf(os.path.join(REPO, URDF))
data = model.createData()
names = [model.names[j] for j in range(1, model.njoints)]
tool = model.getFrameId(TOOL)
rng = np.random.default_rng(args.seed)
base = [0.9, 0.3, 0.05, 0.02, -0.03, 1.2]
tip = [-0.03, -0.12, 0.01, -0.5, 0.01, 0.02]
offsets = [0.0] + list(rng.uniform(-0.02, 0.02, len(names) - 2)) + [0.0]
B = pin.SE3(pin.rpy.rpyToMatrix(*base[3:]), np.array(base[:3]))
T = pin.SE3(pin.rpy.rpyToMatrix(*tip[3:]), np.array(tip[:3]))
lo = np.maximum(model.lowerPositionLimit, -np.pi)
hi = np.minimum(model.upperPositionLimit, np.pi)
qs = rng.uniform(lo, hi, (args.postures, model.nq))
poses = []
for q in qs:
    pin.framesForwardKinematics(model, data, q + np.array(offsets))
    poses.append(B * data.oMf[tool] * T)

header = ["x1", "y1", "z1", "phix1", "phiy1", "phiz1"] + names
for k in range(args.noise_seeds + 1):
    nrng = np.random.default_rng(1000 + k)
    ps, os_ = (0.0, 0.0) if k == 0 else (args.position_std, args.orientation_std)
    with open(os.path.join(args.out, f"ur10_joint_offset_{k}.csv"), "w") as f:
        f.write(",".join(header) + "\n")
        for q, m in zip(qs, poses):
            p = m.translation + ps * nrng.standard_normal(3)
            r = m.rotation @ pin.exp3(os_ * nrng.standard_normal(3))
            row = list(p) + list(pin.rpy.matrixToRpy(r)) + list(q)
            f.write(",".join(repr(float(x)) for x in row) + "\n")
truth = {f"offsetRZ_{n}": o for n, o in zip(names, offsets)}
truth.update({f"base_{c}": v for c, v in zip(["px", "py", "pz", "phix", "phiy", "phiz"], base)})
truth.update({f"{c}_1": v for c, v in zip(["pEEx", "pEEy", "pEEz", "phiEEx", "phiEEy", "phiEEz"], tip)})
json.dump(dict(
    generator="tools/simulate_calibration.py", pinocchio_version=pin.__version__, urdf=URDF,
    urdf_sha256=hashlib.sha256(open(os.path.join(REPO, URDF), "rb").read()).hexdigest(),
    tool_frame=TOOL, calib_level="joint_offset", seed=args.seed, postures=args.postures,
    posture_distribution="uniform within the limits (clamped to +-pi)",
    position_std=args.position_std, orientation_std=args.orientation_std,
    noise_seeds={f"ur10_joint_offset_{k}.csv": (None if k == 0 else 1000 + k)
                 for k in range(args.noise_seeds + 1)},
    truth=truth), open(os.path.join(args.out, "ur10_joint_offset.json"), "w"), indent=1)
print(f"{args.postures} postures, offsets {np.round(offsets, 5)}")
