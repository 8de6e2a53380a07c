# figaroh excite postures project: TIAGo (hey5 hand), head camera measuring the full 6-D
# pose of a marker on the hand; which postures of FIGAROH's 500 candidates to measure.
# The `calibration:` section is FIGAROH's optimal-configuration example
# (figaroh-examples, examples/tiago/config/tiago_config_hey5.yaml) with the candidate
# file shipped here; it has no data_file (excite reads no measurements). The
# `excitation:` section is ours (docs/excitation.md).
robot:
  urdf: tiago_48_hey5.urdf
  mimic: independent
calibration:
  calib_level: joint_offset # full_params /joint_offset
  non_geom: False
  base_frame: xtion_rgb_optical_frame # start_frame of kinematic chain
  tool_frame: hand_tool_link # end_frame of kinematic chain
  base_to_ref_frame: xtion_link # camera frame
  ref_frame: head_2_link # parent joint frame of camera frame
  markers:
    - ref_joint: arm_7_joint
      measure: [True, True, True, True, True, True]
  free_flyer: False
  base_pose: [0.0908, 0.08, 0.0, -1.57, 0.0, 0.0]
  tip_pose: [0.2163, 0.03484, 0.004, 0.0, -1.57, -1.57]
  coeff_regularize: 0.000
  outlier_eps: 0.05 #meter
  sample_configs_file: tiago_calibration_joint_configurations_500_pmb2_hey5.yaml
  nb_sample: 500
excitation:
  # the candidates: calibration.sample_configs_file (FIGAROH's 500)
  noise_std: [1.0e-3, 1.0e-3] # [m, rad] per measured component
  plateau: 0.999 # k: the first k whose O1 is within 0.1% of the curve's peak
