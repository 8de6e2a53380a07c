# figaroh excite postures project: UR10, camera measuring the full 6-D pose of the
# wrist_3 marker; which of 500 seeded random postures to measure. The same file as
# calibration.yaml (figaroh calibrate takes it too) plus an `excitation:` section.
# From calibration.yaml: UR10, camera measuring the full 6-D pose of the
# wrist_3 marker (23 postures). The `calibration:` section is FIGAROH's
# (figaroh-examples, examples/ur10/config/ur10_config.yaml) with data_file pointing
# at the file shipped here; the keys after `# ours` are figaroh-rs additions.
robot:
  urdf: ur10_robot.urdf
calibration:
  calib_level: full_params # joint_offset, full_params
  non_geom: False
  base_frame: universe
  tool_frame: wrist_3_link
  markers:
    - ref_joint: wrist_3_joint
      measure: [True, True, True, True, True, True]
  free_flyer: False
  nb_sample: 29
  base_pose: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  tip_pose: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  coeff_regularize: 0.001
  outlier_eps: 0.02
  data_file: calibration.csv
  # ours
  holdout_every: 5
excitation:
  random: {n: 500, seed: 1, margin: 0.05}
  noise_std: [1.0e-3, 1.0e-3] # [m, rad] per measured component
  plateau: 0.999 # k: the first k whose O1 is within 0.1% of the curve's peak
  # Self-collisions: the UR10 URDF gives meshes only, so every body is capsules along
  # its kinematic extent; 7 cm covers the links' 5-7 cm radius; forearm_link and
  # wrist_2_link are 12 cm apart in every posture (adjacent through wrist_1), as an
  # SRDF would disable.
  collision: {radius: 0.07, excluded_pairs: [[forearm_link, wrist_2_link]]}
