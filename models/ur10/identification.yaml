# figaroh identify project: the UR10's simulated identification record shipped with
# FIGAROH's example (identification_q_simulation.csv, identification_tau_simulation.csv).
# Its `identification:` section is ur10_config.yaml's (FIGAROH's) as it is; ours below.
#
# The record moves only shoulder_pan, elbow and wrist_2 (shoulder_lift, wrist_1 and
# wrist_3 stay at 0): the base parameters of a still joint are not in the data, and
#   figaroh identify models/ur10/identification.yaml
# says so and writes nothing (issue 11) instead of NaN parameters.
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
  # ours
  data:
    positions: {file: identification_q_simulation.csv, columns: [q0, q1, q2, q3, q4, q5]}
    efforts: {file: identification_tau_simulation.csv, columns: [tau1, tau2, tau3, tau4, tau5, tau6]}
    # The torque file has 98 samples, the positions 100.
    rows: [0, 98]
  processing:
    trim: 0
  solver: ols
