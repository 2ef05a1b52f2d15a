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
      limits:
        lower: [0.0, -2.9, -2.9, 0.0]        # m | rad
        upper: [0.5, 2.9, 2.9, 0.2]          # m | rad
        velocity: [1.0, 3.0, 4.0, 0.5]       # m/s | rad/s
        effort: [200.0, 50.0, 30.0, 100.0]   # N | N*m
      initial_positions: [0.08, 0.0, 0.0, 0.0]
