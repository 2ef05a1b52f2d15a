# Omron/Adept Cobra 600, an RRPR SCARA, in standard DH, layered over config/scara.yaml
# (scripts/launch.sh --arm cobra600).
# Where the numbers come from:
# - the DH table and joint limits: the Robotics Toolbox's model of the Cobra 600
#   (petercorke/robotics-toolbox-matlab, models/mdl_cobra600.m, "hardstop limits
#   included"): d1 = 0.387 m, a1 = 0.325 m, a2 = 0.275 m, alpha2 = pi, joint 1 within
#   +-50 deg, joint 2 within +-88 deg, the quill 0..0.210 m; joint 4 has none there,
#   +-pi here;
# - velocity limits: the joint speeds Omron states for the eCobra 600 (386 deg/s,
#   720 deg/s, 1100 mm/s, 1200 deg/s), as we read its data sheet;
# - masses, centres of mass, inertias and effort limits: NOT published. These are
#   estimates (uniform beams and rods of plausible masses): replace them with your
#   arm's, or identify them (scripts/identify.sh --arm cobra600).
# Frame 0 is the base with z up; the quill moves down as q3 grows (alpha2 = pi).
/**:
  ros__parameters:
    robot:
      joint_names: [joint1, joint2, joint3, joint4]
      joint_types: [revolute, revolute, prismatic, revolute]
      dh:
        convention: standard
        a: [0.325, 0.275, 0.0, 0.0]            # m
        d: [0.387, 0.0, 0.0, 0.0]              # m
        alpha: [0.0, 3.141592653589793, 0.0, 0.0]  # rad
        theta: [0.0, 0.0, 0.0, 0.0]            # rad
      gravity: [0.0, 0.0, -9.80665]            # m/s^2, frame 0 (z up)
      links:
        mass: [8.0, 5.0, 1.5, 0.5]             # kg (estimates)
        # frame k of standard DH sits at the far end of link k
        com: [-0.1625, 0.0, 0.0,
              -0.1375, 0.0, 0.0,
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
