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

# Node-specific settings, with their defaults. They are commented out on purpose: a
# node-specific block here would take precedence over `-p name:=value` on the command
# line (rcl prefers the more specific node name), so uncomment only what you change.
# /**/joint_state_simulator:
#   ros__parameters:
#     mode: dynamic                 # dynamic | kinematic (follow reference, report its effort)
#     rate_hz: 1000.0
#     integrator: rk4               # rk4 | semi_implicit
#     substeps: 1
#     command_timeout: 0.1          # s: an older effort_command counts as zero
#     friction:                     # default: robot.friction
#       viscous: [0.0, 0.0, 0.0, 0.0]   # N*s/m | N*m*s/rad
#       coulomb: [0.0, 0.0, 0.0, 0.0]   # N | N*m
#     noise:                        # standard deviations on what is published, 0: none
#       position: [0.0, 0.0, 0.0, 0.0]  # m | rad
#       velocity: [0.0, 0.0, 0.0, 0.0]  # m/s | rad/s
#       effort: [0.0, 0.0, 0.0, 0.0]    # N | N*m
#       seed: 0
#
# /**/reference_generator:
#   ros__parameters:
#     profile: sine                 # sine | quintic | cartesian | excitation | hold
#     rate_hz: 1000.0
#     sine:
#       amplitude: [0.05, 0.5, 0.5, 0.02]   # m | rad
#       frequency: 0.5                      # Hz
#     # quintic: waypoints (4 joint values each) and durations (s, one per waypoint);
#     # cartesian: waypoints (x, y, z in m, frame 0; gamma in rad) and durations: a
#     # joint-space move to the first waypoint, then straight lines in tool space.
#     quintic:
#       waypoints: [0.2, 0.5, -0.5, 0.1,  0.1, -0.5, 0.5, 0.05]
#       durations: [2.0, 2.0]
#     cartesian:
#       waypoints: [0.45, -0.35, 0.40, -0.1,  0.35, -0.30, 0.60, 0.4]
#       durations: [2.0, 2.0]
#     excitation:                   # identification: a finite Fourier series per joint
#       harmonics: 5
#       base_frequency: 0.1         # Hz: one period every 10 s
#       acceleration: [1.5, 8.0, 10.0, 1.5]  # m/s^2 | rad/s^2 limits it stays within
#       scale: 0.9                  # share of the range and limits it may use
#
# /**/computed_torque_controller:
#   ros__parameters:
#     backend: closed_form          # closed_form | pinocchio
#     gains:
#       kp: [400.0, 400.0, 400.0, 400.0]    # 1/s^2 (w^2, w = 20 rad/s)
#       kd: [40.0, 40.0, 40.0, 40.0]        # 1/s (2 w: critically damped)
#     watchdog:
#       timeout: 0.1                # s
#       safe_mode: gravity          # gravity | zero
