# figaroh identify project: a human on a force plate (issue 15). The segments' inertial
# parameters from the plate's wrench: the base wrench (free-flyer rows of the inverse
# dynamics) in the plate's frame equals the measured one.
#
#   figaroh identify models/human/identification.yaml -o human_results
#
# Data: FIGAROH's human example (figaroh-plus, branch tiago-suspension-calib, commit
# 8a39239e, Apache-2.0): human.urdf (43-DoF ISB model, free flyer + 36 joints, the
# anthropometric table of Dumas et al. 2007 as nominal values, 94.53 kg),
# q_forces_30hz_filtered.csv (2692 samples at 30 Hz: configuration q_0..q_42, then the
# plate wrench Fx Fy Fz Mx My Mz: forces in the world frame, moments about the plate
# origin, low-passed at 5 Hz before the file was written), human_config.yaml
# (FIGAROH's configuration, as shipped). The identification: section up to # ours is
# FIGAROH's human_config.yaml but for the cut-off (see below).
robot:
  urdf: human.urdf
identification:
  robot_params:
    - q_lim_def: 1.57
      dq_lim_def : 5.0
      ddq_lim_def : 20.0
      tau_lim_def : 4.0
      fv : None
      fs : None
      Ia : None
      offset : None
      Iam6 : None
      fvm6 : None
      fsm6 : None
      ratio_essential : None
  problem_params:
    - is_external_wrench : True
      is_joint_torques : False
      force_torque : ['All']
      external_wrench_offsets : False
      has_friction : False
      has_joint_offset : False
      has_actuator_inertia : False
      is_static_regressor : True
      is_inertia_regressor : True
      has_coupled_wrist: False
      embedded_forces : False
  processing_params:
    # CHANGED from FIGAROH's 10 Hz: the configuration and the wrench both through the
    # same zero-phase 4th-order Butterworth at 3 Hz (bandwidths matched: the plate was
    # low-passed at 5 Hz before the file was written, the positions not, and
    # accelerations from 30 Hz positions are the noisy side). docs/identification.md
    # gives the figures at 5 and 3 Hz.
    - cut_off_frequency_butterworth: 3.0
      ts : 0.033333333333333333
  # ours
  data:
    positions:
      file: q_forces_30hz_filtered.csv
      columns: [q_0, q_1, q_2, q_3, q_4, q_5, q_6, q_7, q_8, q_9, q_10, q_11, q_12, q_13, q_14, q_15, q_16, q_17, q_18, q_19, q_20, q_21, q_22, q_23, q_24, q_25, q_26, q_27, q_28, q_29, q_30, q_31, q_32, q_33, q_34, q_35, q_36, q_37, q_38, q_39, q_40, q_41, q_42]
    efforts:
      file: q_forces_30hz_filtered.csv
      columns: [Fx, Fy, Fz, Mx, My, Mz]
  external_wrench:
    # The plate's frame is the world's (forces in the world frame, moments about the
    # plate origin, which the record's world origin is).
    plate_xyz: [0.0, 0.0, 0.0]
    plate_rpy: [0.0, 0.0, 0.0]
    total_mass: plate
  processing:
    filter_order: 4
    trim: 20
  # The physically consistent segments (the identified URDF): the anthropometric table
  # as the entropic prior, the total mass the plate's, every segment's mass within
  # [0.5, 1.5] of the table's, the ISB model's massless links between the axes of a
  # multi-axis joint at most 0.1 kg (the record alone does not separate the masses of
  # neighbouring segments: without the band the thorax goes to half the table's).
  physical:
    mass_ratio: [0.5, 1.5]
    massless_max: 0.1
  solver: ols
  validation:
    fraction: 0.2
