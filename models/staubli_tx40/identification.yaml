# figaroh identify project: Staubli TX40, dynamic identification from motor-side
# encoder positions and motor efforts (45 000 samples at 5 kHz, Gautier et al.'s
# record shipped with FIGAROH's example).
#
#   figaroh identify models/staubli_tx40/identification.yaml -o tx40_results
#
# The `identification:` section up to `# ours` is FIGAROH's (TX40_config.yaml, as
# shipped; its friction, rotor-inertia and coupled-wrist values are the published
# reference and serve here as nominal values for comparison only). The keys after
# `# ours` say what FIGAROH's Python script hard-codes. Schema: docs/identification.md.
robot:
  urdf: tx40_mdh_modified.urdf
identification:
  robot_params:
    - q_lim_def: 1.57
      fv : [8.05, 5.53, 1.97, 1.11, 1.86, 0.65]
      fs : [7.14, 8.26, 6.34, 2.48, 3.03, 0.282]
      Ia : [0.362, 0.362, 0.0988, 0.0313, 0.0468, 0.0105]
      offset : [0.392, 1.37, 0.326, -0.102, -0.0288, 0.127]
      Iam6 : 0.00964
      fvm6 : 0.616
      fsm6 : 1.95
      reduction_ratio : [32.0, 32.0, 45.0, -48.0, 45.0, 32.0]
      ratio_essential : 30.0
      dq_lim_def : [0.05009095, 0.05009095, 0.07504916, 0.0715585,  0.05585054, 0.12217305]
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
      has_coupled_wrist: True
      embedded_forces : False
  processing_params:
    - cut_off_frequency_butterworth: 100.0
      ts : 0.0002
  tls_params:
    - mass_load : 0.0
      which_body_loaded : 0.0
      sync_joint_motion : False
  # ours
  data:
    positions:
      file: pos_read_data.csv
      columns: [Joint_1, Joint_2, Joint_3, Joint_4, Joint_5, Joint_6]
      unit: rad
      side: motor
      # The encoders' zero against the URDF's (modified DH) zero: FIGAROH's script
      # adds -pi/2 to joint 2 and +pi/2 to joint 3.
      offsets: [0.0, -1.5707963267948966, 1.5707963267948966, 0.0, 0.0, 0.0]
    efforts:
      file: curr_data.csv
      columns: [Joint_1, Joint_2, Joint_3, Joint_4, Joint_5, Joint_6]
      # Motor efforts; FIGAROH applies no torque constant (gains 1, torques in N·m).
      kind: motor_current
  transmission:
    # q_motor = K q with K = diag(reduction_ratio) and motor 6 turning with joint 5:
    # q_motor6 = 32 (q5 + q6) (the coupled wrist); tau = K^T (g . i).
    coupling:
      - {motor: 6, joint: 5, ratio: 32.0}
    drive_gains: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
  processing:
    filter_order: 4
    # No `trim`: the default cuts, at both ends of every signal, the samples the
    # zero-phase filter's edge transient reaches (422 here; FIGAROH's 5 x the order,
    # 20, leaves transients of ~1e-3 that bias the friction: issue 19).
    # scipy.signal.decimate by 10, twice (the run behind the published tables).
    decimation: [10, 10]
    # Rows where a joint turns slower than dq_lim_def leave that joint's equations
    # (sign(dq) is noise there; keeping them biases the Coulomb friction low).
    dead_band: dq_lim_def
  solver: wls
  validation:
    fraction: 0.2
