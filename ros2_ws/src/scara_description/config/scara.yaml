# The PRRP SCARA of the course report, in SI units (m, rad, kg, N, N*m).
# A ROS 2 parameter file: every node reads the robot from the same block with
#   --ros-args --params-file config/scara.yaml
# and the core library loads the same file without ROS
# (scara_kinematics.description.load_description).
#
# Standard (distal) DH, frame k moves with link k:
#   A_k = Rz(theta_k) Tz(d_k) Tx(a_k) Rx(alpha_k)
# Joint order everywhere: [b1 (rail, m), theta2 (rad), theta3 (rad), b4 (quill, m)].
/**:
  ros__parameters:
    robot:
      joint_names: [joint1, joint2, joint3, joint4]
      joint_types: [prismatic, revolute, revolute, prismatic]
      dh:
        convention: standard                 # A_k = Rz(theta) Tz(d) Tx(a) Rx(alpha); or modified (Craig's)
        a: [0.0, 0.400, 0.250, 0.0]          # m
        d: [0.0, 0.2577, 0.0, 0.0]           # m (offset added to b for prismatic joints)
        alpha: [1.5707963267948966, 0.0, 0.0, 0.0]  # rad
        theta: [0.0, 0.0, 0.0, 0.0]          # rad (offset added to theta for revolute joints)
      base_frame: base_link
      tool_frame: tool0
      # Frame 0 has the world's up along +y0 (the seed's Simscape link-0 frame is
      # frame 0 rotated by Rx(-pi/2)): only the quill (b4) carries gravity.
      gravity: [0.0, -9.80665, 0.0]          # m/s^2, in frame 0
      links:
        mass: [5.0, 3.0, 2.0, 0.5]           # kg
        # centre of mass of link k in frame k, (x, y, z) per link, m
        com: [0.0, 0.0, 0.0,
              -0.2, 0.0, 0.0,
              -0.125, 0.0, 0.0,
              0.0, 0.0, -0.1]
        # inertia about the centre of mass, frame-k axes, kg*m^2:
        # (ixx, iyy, izz, ixy, ixz, iyz) per link
        inertia: [0.05, 0.05, 0.05, 0.0, 0.0, 0.0,
                  0.0018, 0.0409, 0.0409, 0.0, 0.0, 0.0,
                  0.000833, 0.010833, 0.010833, 0.0, 0.0, 0.0,
                  0.001679, 0.001679, 0.000025, 0.0, 0.0, 0.0]
        # Optional (the seed's Part 5 method): com and inertia above are given in a
        # link (CAD) frame, placed in frame k by the rotation Q (roll, pitch, yaw,
        # rad, R = Rz(yaw) Ry(pitch) Rx(roll)) and the offset T (m) of its origin:
        #   [I]_k = Q [I]_link Q^T,  [c]_k = Q [c]_link + T.
        # All zero: the link frame is the DH frame.
        frame_rpy: [0.0, 0.0, 0.0,  0.0, 0.0, 0.0,  0.0, 0.0, 0.0,  0.0, 0.0, 0.0]
        frame_offset: [0.0, 0.0, 0.0,  0.0, 0.0, 0.0,  0.0, 0.0, 0.0,  0.0, 0.0, 0.0]
      # Joint friction, tau_f = viscous qd + coulomb sign(qd): the simulator applies it,
      # the controller compensates it; scripts/identify.sh writes what it identified.
      friction:
        viscous: [0.0, 0.0, 0.0, 0.0]        # N*s/m | N*m*s/rad
        coulomb: [0.0, 0.0, 0.0, 0.0]        # N | N*m
      limits:
        lower: [0.0, -2.9, -2.9, 0.0]        # m | rad
        upper: [0.5, 2.9, 2.9, 0.2]          # m | rad
        velocity: [1.0, 3.0, 4.0, 0.5]       # m/s | rad/s
        effort: [200.0, 50.0, 30.0, 100.0]   # N | N*m
      initial_positions: [0.08, 0.0, 0.0, 0.0]

# Node-specific settings, with their defaults (written from the nodes' schemas by
# scripts/generate_parameters.py: do not edit below; docs/parameters.md says more).
# They are commented out on purpose: a node-specific block here would take precedence
# over `-p name:=value` on the command line (rcl prefers the more specific node name),
# so uncomment only what you change.
# /**/reference_generator:
#   ros__parameters:
#     profile: sine                     # sine | quintic | cartesian | excitation | hold
#     rate_hz: 1000.0                   # Hz; [1, 20000]
#     start_positions: [0.08, 0.0, 0.0, 0.0]  # m | rad; default robot.initial_positions
#     sine:
#       amplitude: [0.05, 0.5, 0.5, 0.02]  # m | rad; live
#       frequency: 0.5                  # Hz; [1e-06, 1000]; live
#     quintic:
#       waypoints: [0.2, 0.5, -0.5, 0.1, 0.1, -0.5, 0.5, 0.05]  # any length; with profile quintic
#       durations: [2.0, 2.0]           # s; any length, each >= 0; with profile quintic
#     cartesian:
#       waypoints: [0.45, -0.35, 0.4, -0.1, 0.35, -0.3, 0.6, 0.4]  # any length; with profile cartesian
#       durations: [2.0, 2.0]           # s; any length, each >= 0; with profile cartesian
#     excitation:
#       harmonics: 5                    # [2, 5]; with profile excitation
#       base_frequency: 0.1             # Hz; [0.001, 10]; with profile excitation
#       acceleration: [1.5, 8.0, 10.0, 1.5]  # m/s^2 | rad/s^2; 4 values, each >= 1e-06; with profile excitation
#       scale: 0.9                      # [0.01, 1]; with profile excitation
#     publish_ahead: 0.002              # s; [0, 1]; default 2 / rate_hz
#     lockstep: false
#
# /**/joint_state_simulator:
#   ros__parameters:
#     mode: dynamic                     # dynamic | kinematic
#     rate_hz: 1000.0                   # Hz; [1, 20000]
#     command_timeout: 0.1              # s; [0.001, 3600]
#     command_timeout_action: hold      # hold | zero
#     integrator: rk4                   # rk4 | semi_implicit
#     substeps: 1                       # [1, 1000]
#     friction:
#       viscous: [0.0, 0.0, 0.0, 0.0]   # N*s/m | N*m*s/rad; 4 values, each >= 0; default robot.friction.viscous
#       coulomb: [0.0, 0.0, 0.0, 0.0]   # N | N*m; 4 values, each >= 0; default robot.friction.coulomb
#     noise:
#       position: [0.0, 0.0, 0.0, 0.0]  # m | rad; 4 values, each >= 0
#       velocity: [0.0, 0.0, 0.0, 0.0]  # m/s | rad/s; 4 values, each >= 0
#       effort: [0.0, 0.0, 0.0, 0.0]    # N | N*m; 4 values, each >= 0
#       seed: 0                         # [0, 2147483647]
#     clock:
#       publish: false
#       real_time_factor: 1.0           # [0, 1000]
#     lockstep: false
#     lockstep_timeout: 1.0             # s; [0.01, 3600]
#     lockstep_recorder: ''
#
# /**/computed_torque_controller:
#   ros__parameters:
#     backend: closed_form              # closed_form | generated | pinocchio
#     gains:
#       kp: [400.0, 400.0, 400.0, 400.0]  # 1/s^2; 4 values, each >= 0; live
#       kd: [40.0, 40.0, 40.0, 40.0]    # 1/s; 4 values, each >= 0; live
#     watchdog:
#       timeout: 0.1                    # s; [0.001, 3600]; live
#       safe_mode: gravity              # gravity | zero; live
#     activation:
#       tolerance: [0.005, 0.01, 0.01, 0.005]  # m | rad; 4 values, each >= 0
#     stale_after: 0.005                # s; [0, 10]
#     lockstep: false
#     constraints:
#       joint1:
#         trajectory: 0.0               # m | rad; [0, 1000]; live
#         goal: 0.0                     # m | rad; [0, 1000]; live
#       joint2:
#         trajectory: 0.0               # m | rad; [0, 1000]; live
#         goal: 0.0                     # m | rad; [0, 1000]; live
#       joint3:
#         trajectory: 0.0               # m | rad; [0, 1000]; live
#         goal: 0.0                     # m | rad; [0, 1000]; live
#       joint4:
#         trajectory: 0.0               # m | rad; [0, 1000]; live
#         goal: 0.0                     # m | rad; [0, 1000]; live
#       goal_time: 0.5                  # s; [0, 3600]; live
#       stopped_velocity_tolerance: 0.01  # m/s | rad/s; [0, 1000]; live
#     goal_stamp_tolerance: 0.5         # s; [0, 3600]; live
#     action_monitor_rate: 20.0         # Hz; [0.1, 1000]
#
# /**/jacobian_publisher:
#   ros__parameters:
#     singularity_threshold: 0.05       # [0, 1]; live
#
# /**/state_publisher:
#   ros__parameters:
#     publish_frequency: 20.0           # Hz; [0.1, 1000]
#     frame_prefix: ''
#     base:
#       parent_frame: ''
#       xyz: [0.0, 0.0, 0.0]            # m; 3 values
#       rpy: [0.0, 0.0, 0.0]            # rad; 3 values
#
# /**/kinematics_server:
#   ros__parameters:
#     ik:
#       orientation_tolerance: 1e-06    # [0, 1]; live
#       reach_tolerance: 1e-09          # m; [0, 0.01]; live
#       quaternion_tolerance: 1e-06     # [0, 0.1]; live
#     singularity_threshold: 0.05       # [0, 1]; live
#
# /**/dynamics_server:
#   ros__parameters:
#     backend: closed_form              # closed_form | generated | pinocchio
#
# /**/viewer:
#   ros__parameters:
#     host: 127.0.0.1
#     port: 7000                        # [1, 65535]
#     rate_hz: 30.0                     # Hz; [0.1, 30]
#     trail_seconds: 3.0                # s; [0, 60]
#     base:
#       parent_frame: ''
#       xyz: [0.0, 0.0, 0.0]            # m; 3 values
#       rpy: [0.0, 0.0, 0.0]            # rad; 3 values
#
# /**/foxglove_bridge:
#   ros__parameters:
#     host: 127.0.0.1
#     port: 8765                        # [1, 65535]
#     allow_client_publish: false
#     allow_parameters: false
#     allow_services: false
#
# Every managed node (simulator, reference, controller, state publisher), and every node:
# /**:
#   ros__parameters:
#     autostart: true
#     realtime_priority: 0              # [0, 99]
#     diagnostics:
#       period: 1.0                     # s; [0.1, 60]
