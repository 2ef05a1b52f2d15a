# The Cobra 600 of cobra600.yaml written in modified DH (Craig's convention): an RRPR
# in modified DH, layered over config/scara.yaml (scripts/launch.sh --arm
# cobra600_modified). Row k holds a_{k-1}, alpha_{k-1}, d_k and theta_k, with
# A_k = Rx(alpha_{k-1}) Tx(a_{k-1}) Rz(theta_k) Tz(d_k); frame k sits on joint k's axis.
# The same arm, so the same numbers (see cobra600.yaml for where they come from): the
# standard table's product Rz Tz(0.387) Tx(0.325) | Rz Tx(0.275) Rx(pi) | Tz | Rz regroups
# into Craig's rows Tz(0.387) Rz | Tx(0.325) Rz | Tx(0.275) Rx(pi) Tz | Rz. The links'
# centres of mass move with their frames: links 1 and 2 now have theirs ahead of the
# frame (+x) instead of behind it; links 3 and 4 keep the same frames.
/**:
  ros__parameters:
    robot:
      joint_names: [joint1, joint2, joint3, joint4]
      joint_types: [revolute, revolute, prismatic, revolute]
      dh:
        convention: modified
        a: [0.0, 0.325, 0.275, 0.0]            # m: a_{k-1}
        d: [0.387, 0.0, 0.0, 0.0]              # m: d_k
        alpha: [0.0, 0.0, 3.141592653589793, 0.0]  # rad: alpha_{k-1}
        theta: [0.0, 0.0, 0.0, 0.0]            # rad: theta_k
      gravity: [0.0, 0.0, -9.80665]            # m/s^2, frame 0 (z up)
      links:
        mass: [8.0, 5.0, 1.5, 0.5]             # kg (estimates)
        # frame k of modified DH sits on joint k's axis, at the near end of link k
        com: [0.1625, 0.0, 0.0,
              0.1375, 0.0, 0.0,
              0.0, 0.0, -0.1,
              0.0, 0.0, 0.0]
        # (ixx, iyy, izz, ixy, ixz, iyz) about the centre of mass, kg*m^2 (estimates)
        inertia: [0.01333, 0.0771, 0.0771, 0.0, 0.0, 0.0,
                  0.00833, 0.0357, 0.0357, 0.0, 0.0, 0.0,
                  0.01546, 0.01546, 0.0003, 0.0, 0.0, 0.0,
                  0.000238, 0.000238, 0.0004, 0.0, 0.0, 0.0]
      limits:
        lower: [-0.8726646259971648, -1.5358897417550099, 0.0, -3.141592653589793]
        upper: [0.8726646259971648, 1.5358897417550099, 0.21, 3.141592653589793]
        velocity: [6.737, 12.566, 1.1, 20.944]  # rad/s | m/s
        effort: [100.0, 50.0, 200.0, 10.0]      # N*m | N (estimates)
      initial_positions: [0.0, 0.5, 0.05, 0.0]  # the elbow bent: q2 = 0 is singular
    # the reference's defaults are the seed's (rail, quill in m): these fit this arm
    sine:
      amplitude: [0.3, 0.4, 0.05, 0.5]         # rad | m
    quintic:
      waypoints: [0.3, 1.0, 0.1, 0.5, -0.3, 0.6, 0.02, -0.5]
    cartesian:
      # (x, y, z, gamma): the tool in frame 0 (m) and its turn about z, q1 + q2 - q4 (rad)
      waypoints: [0.45, 0.25, 0.3, 0.3, 0.5, -0.1, 0.25, -0.2]
    excitation:
      acceleration: [8.0, 10.0, 1.5, 10.0]     # rad/s^2 | m/s^2
