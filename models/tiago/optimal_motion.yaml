# figaroh excite motion project: TIAGo torso + 7-joint arm (8 joints), FIGAROH's example
# settings of examples/tiago/optimal_trajectory (figaroh-examples c0b5c7f): 2 segments of
# 3 waypoints 1.5 s apart, 50 Hz, limits softened by 10%, velocity and torque limits at
# every sample, the forearm and wrist against the torso, the base and the head.
#
#   figaroh excite motion models/tiago/optimal_motion.yaml -o out_tiago_motion
#
# The identification model (columns, friction, offsets, active joints) is that of
# identification.yaml (the same `identification:` section, without its record: a design
# needs none).
robot:
  urdf: tiago_48_schunk.urdf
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
excitation:
  collision:
    # Capsules of 7 cm around the links without collision primitives (the arm, head and
    # torso meshes), as optimal_postures.yaml's candidates were filtered.
    radius: 0.07
    # The pairs FIGAROH's example tests.
    pairs: [[arm_4_link, torso_fixed_column_link], [arm_4_link, torso_lift_link], [arm_4_link, head_2_link],
            [arm_5_link, torso_fixed_column_link], [arm_5_link, torso_lift_link], [arm_5_link, head_2_link],
            [arm_6_link, torso_fixed_column_link], [arm_6_link, torso_lift_link], [arm_6_link, head_2_link],
            [arm_7_link, torso_fixed_column_link], [arm_7_link, torso_lift_link], [arm_7_link, head_2_link],
            [arm_4_link, torso_fixed_link], [arm_7_link, torso_fixed_link]]
  motion:
    ts: 0.02
    segments: 2
    waypoints: 3
    spacing: 1.5
    soften: 0.1
    min_distance: 0.01
    starts: 4
    seed: 1
