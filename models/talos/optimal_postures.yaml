# figaroh excite postures project: which of the 61 recorded postures of the TALOS
# record below a calibration needs (the record's own postures are the candidates: the
# CSV's t, x1, y1, z1 columns are skipped). The same file as calibration.yaml plus an
# `excitation:` section. From calibration.yaml:
# figaroh calibrate project: TALOS torso + left arm, contact points: the position of
# the point of the left gripper touching the environment, measured in the robot's
# base frame at 61 postures (figaroh-examples examples/talos, data
# talos_left_arm_02_10_contact.csv). The `calibration:` section is FIGAROH's
# (examples/talos/config/talos_config.yaml) with data_file pointing at the file
# shipped here; base_pose starts at FIGAROH's talos example guess [-0.16, 0.047, 0.16].
robot:
  urdf: talos_full_v2.urdf
  # its 24 <mimic> joints (the grippers), not in the chain calibrated, as independent joints (as
  # Pinocchio and FIGAROH); without this key a <mimic> joint is an error.
  mimic: independent
calibration:
  calib_level: full_params
  non_geom: False
  base_frame: universe
  tool_frame: gripper_left_base_link
  markers:
    - ref_joint: gripper_left_base_link
      measure: [True, True, True, False, False, False]
  free_flyer: False
  nb_sample: 29
  base_pose: [-0.16, 0.047, 0.16, 0.0, 0.0, 0.0]
  tip_pose: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  coeff_regularize: 0.001
  outlier_eps: 0.02
  data_file: talos_left_arm_02_10_contact.csv
  sample_configs_file: None
  # ours
  holdout_every: 5
excitation:
  candidates: talos_left_arm_02_10_contact.csv
  noise_std: [1.0e-3, 1.0e-3] # [m, rad] per measured component
  plateau: 0.999 # k: the first k whose O1 is within 0.1% of the curve's peak
