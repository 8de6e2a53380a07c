# Origin: written while trying `figaroh identify` as a FIGAROH user would (on main
# 09f1d61: 73 base parameters, stacked OLS RMSE 0.7329 N·m, FIGAROH 1.0.2: 73, 0.7331;
# FIGAROH's figures in tests/fixtures/figaroh_reference/README.md),
# shipped by issue 11 with `robot.mimic: independent` instead of an edited URDF copy.
# Every CHANGED line is an edit FIGAROH's own section needed (the FIGAROH-projects issue).
# figaroh identify project: TIAGo (torso + 7-joint arm), reproducing FIGAROH 1.0.2's
# examples/tiago/identification.py (figaroh-examples c0b5c7f) on the shipped record.
#
#   figaroh identify models/tiago/identification.yaml -o out_tiago
#
# FIGAROH's example reads config/tiago_unified_config.yaml (unified format) and sets in
# the script: active_joints (torso + arm_1..7), reduction_ratio and kmotor per joint,
# truncate=(921, 6791), decimate by 10. The `identification:` section below is
# FIGAROH's legacy tiago_config.yaml section (same values as the unified file's
# tasks.identification) with the edits figaroh-rs required, each marked CHANGED.
robot:
  urdf: tiago_48_schunk.urdf
  # The URDF's one <mimic> joint (gripper_right_finger_joint, not identified here) as an
  # independent joint, as Pinocchio and FIGAROH read it (default: an error).
  mimic: independent
identification:
  robot_params:
    - q_lim_def: 1.57
      # CHANGED: FIGAROH's lists have 12 zeros; figaroh-rs wants one per active joint.
      fv : [0, 0, 0, 0, 0, 0, 0, 0]
      fs : [0, 0, 0, 0, 0, 0, 0, 0]
      Ia : [0, 0, 0, 0, 0, 0, 0, 0]
      offset : [0, 0, 0, 0, 0, 0, 0, 0]
      Iam6 : 0
      fvm6 : 0
      fsm6 : 0
      # CHANGED: the YAML's [32, 32, 45, -48, 45, 32] are TX40 values; FIGAROH's
      # script replaces them with these (torso, arm_1..7).
      reduction_ratio : [1, 100, 100, 100, 100, 336, 336, 336]
      ratio_essential : 30.0
      # CHANGED: 6 TX40 values, rejected for 8 joints although unused without a dead band.
      # dq_lim_def : [0.05009095, 0.05009095, 0.07504916, 0.0715585,  0.05585054, 0.12217305]
      ddq_lim_def : 20.0
      tau_lim_def : 4.0
  problem_params:
    - is_external_wrench : False
      is_joint_torques : True
      force_torque : None
      external_wrench_offsets : False
      has_friction : True
      has_joint_offset : True
      has_actuator_inertia : True
      is_static_regressor : True
      is_inertia_regressor : True
      # CHANGED: True needs a transmission coupling here; FIGAROH 1.0.2's regressor
      # ignores the flag (no coupled-motor columns), so False reproduces it.
      has_coupled_wrist: False
      embedded_forces : False
      active_joints: ["torso_lift_joint",
                     "arm_1_joint",
                     "arm_2_joint",
                     "arm_3_joint",
                     "arm_4_joint",
                     "arm_5_joint",
                     "arm_6_joint",
                     "arm_7_joint"]
  processing_params:
    # CHANGED: FIGAROH says ts 0.0002 (5000 Hz) and 100 Hz; the record's t column
    # has a mean period of 0.0100 s (100 Hz). FIGAROH's Butterworth is
    # butter(4, 100 / (5000/2)) = 0.04 of Nyquist, i.e. 2 Hz at the real 100 Hz, and it
    # differentiates with the real timestamps (np.gradient(v, t)).
    - cut_off_frequency_butterworth: 2.0
      ts : 0.01
  tls_params:
    - mass_load : 0.0
      which_body_loaded : 0.0
      sync_joint_motion : False
  # ours
  data:
    positions:
      file: tiago_position.csv
      columns: ["- torso_lift_joint_position", "- arm_1_joint_position", "- arm_2_joint_position",
                "- arm_3_joint_position", "- arm_4_joint_position", "- arm_5_joint_position",
                "- arm_6_joint_position", "- arm_7_joint_position"]
    velocities:
      file: tiago_velocity.csv
      columns: ["- torso_lift_joint_velocity", "- arm_1_joint_velocity", "- arm_2_joint_velocity",
                "- arm_3_joint_velocity", "- arm_4_joint_velocity", "- arm_5_joint_velocity",
                "- arm_6_joint_velocity", "- arm_7_joint_velocity"]
    efforts:
      file: tiago_effort.csv
      columns: ["- torso_lift_joint_effort", "- arm_1_joint_effort", "- arm_2_joint_effort",
                "- arm_3_joint_effort", "- arm_4_joint_effort", "- arm_5_joint_effort",
                "- arm_6_joint_effort", "- arm_7_joint_effort"]
      # tau = reduction_ratio * kmotor * effort (FIGAROH's TiagoIdentification).
      kind: motor_current
      # FIGAROH also adds 9.81 * (torso subtree mass, 18.906 kg) to the torso force. (The
      # torso's offset column off13, grouped into the m13 / Ia13 base parameters, would
      # absorb it: the fit is the same either way, the offset's value is FIGAROH's with it.)
      added: [185.468, 0, 0, 0, 0, 0, 0, 0]
    # FIGAROH: truncate=(921, 6791), before filtering: 5870 samples.
    rows: [921, 6791]
  transmission:
    # FIGAROH's kmotor per joint (torso, arm_1..7).
    drive_gains: [1, 0.136, 0.136, -0.087, -0.087, -0.0613, -0.0613, -0.0613]
  processing:
    filter_order: 4
    # FIGAROH's _apply_filters: medfilt(5) then filtfilt, on positions and velocities.
    median_kernel: 5
    # FIGAROH trims nothing after filtering.
    trim: 0
    # FIGAROH: solve(decimate=True) -> scipy.signal.decimate(q=10) once, per joint.
    decimation: [10]
  # FIGAROH's solve() reports the OLS (QR) fit; WLS only with problem.wls: true.
  solver: ols
  # Ours: cross-validation on the last 20% of the record, fitted on the first 80% (the
  # reported fit stays on the whole record, as FIGAROH's).
  validation:
    fraction: 0.2
