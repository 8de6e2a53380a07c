# figaroh calibrate project: a human's geometric calibration from a static T-pose
# (issue 15). The model's segments scaled to the joint centres of 35 Plug-in-Gait
# markers, the T-pose fitted by inverse kinematics, every marker located in its
# segment, the anthropometric table's masses and inertias rescaled to the subject.
#
#   figaroh calibrate models/human/calibration.yaml -o human_calibration
#
# Data: FIGAROH's human example (figaroh-plus, branch tiago-suspension-calib, commit
# 8a39239e, Apache-2.0): Calib01.csv (11 frames) and Calib02.csv (101 frames) of the
# T-pose, time [s], then x y z [mm] of the 35 markers, then the plate's wrench.
# FIGAROH's script uses Calib01.csv only; here it is the fit and Calib02.csv is held
# out (evaluated, never fitted).
robot:
  urdf: human.urdf
tpose:
  fit:
    file: Calib01.csv
  heldout:
    file: Calib02.csv
    # In Calib02.csv every arm marker carries the other side's label (LSHO is on the
    # subject's right in all 101 frames, judged by LASI-RASI, and so are LELB, LWRA,
    # LWRB, LFIN; the head, trunk, pelvis and legs are labelled as in Calib01.csv).
    # figaroh refuses such a file; these pairs say the labels are exchanged.
    swap: [[LSHO, RSHO], [LELB, RELB], [LWRA, RWRA], [LWRB, RWRB], [LFIN, RFIN]]
  unit: mm
  # Full joint widths [m]: FIGAROH's script's values (it halves them).
  widths: {knee: 0.1075, ankle: 0.0925, elbow: 0.0625, wrist: 0.0725}
  # The subject's mass: the plate's mean vertical force over the fit frames / g.
  mass: plate
  # The inverse kinematics' pull towards the T-pose (FIGAROH's 1e-2).
  regularisation: 0.01
