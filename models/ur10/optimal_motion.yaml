# figaroh excite motion project: UR10, the 6 joints of FIGAROH's ur10_config.yaml
# (rigid bodies only: no friction, offset or rotor inertia, as its identification).
#
#   figaroh excite motion models/ur10/optimal_motion.yaml -o out_ur10_motion
#
# The `identification:` section is identification.yaml's (FIGAROH's ur10_config.yaml)
# without its record. FIGAROH's own UR10 trajectory example fails (condition number inf).
robot:
  urdf: ur10_robot.urdf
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
      reduction_ratio : None
      ratio_essential : None
  problem_params:
    - is_external_wrench : False
      is_joint_torques : True
      force_torque : ['All']
      external_wrench_offsets : False
      has_friction : False
      has_joint_offset : False
      has_actuator_inertia : False
      is_static_regressor : True
      is_inertia_regressor : True
      has_coupled_wrist : False
      embedded_forces : False
  processing_params:
    # CHANGED: 100 Hz is above the Nyquist frequency of ts 0.01 (50 Hz).
    - cut_off_frequency_butterworth: 10.0
      ts : 0.01
  tls_params:
    - mass_load : None
      which_body_loaded : None
      sync_joint_motion : False
excitation:
  # Self-collisions as optimal_postures.yaml: capsules of 7 cm along every body (the URDF
  # gives meshes only); forearm_link and wrist_2_link are always 12 cm apart.
  collision: {radius: 0.07, excluded_pairs: [[forearm_link, wrist_2_link]]}
  motion:
    ts: 0.02
    segments: 2
    waypoints: 3
    spacing: 1.5
    soften: 0.1
    min_distance: 0.0
