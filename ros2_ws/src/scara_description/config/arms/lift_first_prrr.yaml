# A lift-first PRRR desktop SCARA (the lift, then shoulder, elbow and wrist), in
# standard DH, layered over config/scara.yaml (scripts/launch.sh --arm lift_first_prrr).
# Where the numbers come from: a design example of our own, of the size of the desktop
# arms of this layout (a 200 mm upper arm, a 150 mm forearm, a 40 mm tool offset, a
# 250 mm lift); nothing here is a product's data. Frame 0 is the base with z up.
/**:
  ros__parameters:
    robot:
      joint_names: [joint1, joint2, joint3, joint4]
      joint_types: [prismatic, revolute, revolute, revolute]
      dh:
        convention: standard
        a: [0.0, 0.2, 0.15, 0.04]              # m
        d: [0.1, 0.05, 0.0, -0.03]             # m
        alpha: [0.0, 0.0, 0.0, 0.0]            # rad
        theta: [0.0, 0.0, 0.0, 0.0]            # rad
      gravity: [0.0, 0.0, -9.80665]            # m/s^2, frame 0 (z up)
      links:
        mass: [1.0, 1.2, 0.8, 0.3]             # kg
        com: [0.0, 0.0, -0.02,
              -0.1, 0.0, 0.0,
              -0.075, 0.0, 0.0,
              -0.02, 0.0, 0.0]
        inertia: [0.002, 0.002, 0.003, 0.0, 0.0, 0.0,
                  0.0005, 0.0045, 0.0045, 0.0, 0.0, 0.0,
                  0.0003, 0.0017, 0.0017, 0.0, 0.0, 0.0,
                  0.00005, 0.0001, 0.0001, 0.0, 0.0, 0.0]
      limits:
        lower: [0.0, -2.5, -2.6, -3.0]
        upper: [0.25, 2.5, 2.6, 3.0]
        velocity: [0.5, 3.0, 4.0, 6.0]         # m/s | rad/s
        effort: [60.0, 10.0, 6.0, 2.0]         # N | N*m
      initial_positions: [0.1, 0.3, 0.9, 0.0]
    sine:
      amplitude: [0.05, 0.5, 0.5, 0.5]         # m | rad
    quintic:
      waypoints: [0.2, 0.5, 1.2, 0.5, 0.05, -0.5, 0.6, -0.5]
    cartesian:
      # (x, y, z, gamma): the tool in frame 0 (m) and its turn about z, q2 + q3 + q4 (rad)
      waypoints: [0.25, 0.15, 0.22, 1.0, 0.2, -0.1, 0.14, 0.2]
    excitation:
      acceleration: [1.5, 8.0, 10.0, 10.0]     # m/s^2 | rad/s^2
