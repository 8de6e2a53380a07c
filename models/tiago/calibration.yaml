# figaroh calibrate project: TIAGo, motion capture measuring the position of one
# hand marker (34 postures; torso_lift_joint [m] and arm_1..7 [rad]). The
# `calibration:` section is FIGAROH's legacy layout with the values of
# figaroh-examples' examples/tiago/config/tiago_unified_config.yaml (tasks.calibration);
# base_pose / tip_pose are its base_pose / tool_pose (only starting values here: the
# closed-form frame estimate replaces them when the marker position is measured).
robot:
  urdf: tiago_48_schunk.urdf
  # its 2 <mimic> joints (the gripper fingers), not in the chain calibrated, as independent joints (as
  # Pinocchio and FIGAROH); without this key a <mimic> joint is an error.
  mimic: independent
calibration:
  calib_level: full_params
  non_geom: False
  base_frame: universe
  tool_frame: wrist_ft_tool_link
  markers:
    - ref_joint: arm_7_joint
      measure: [True, True, True, False, False, False]
  free_flyer: False
  nb_sample: 500
  base_pose: [0.0908, 0.08, 0.0, -1.57, 0.0, 0.0]
  tip_pose: [0.2163, 0.03484, 0.004, 0.0, -1.57, -1.57]
  coeff_regularize: 0.0
  outlier_eps: 0.05
  data_file: qualysis_base_hand_calibration.csv
  sample_configs_file: None
  # ours
  holdout_every: 5
