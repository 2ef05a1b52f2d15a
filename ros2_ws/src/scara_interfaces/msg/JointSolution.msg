# One inverse-kinematics solution.
# Joint order robot.joint_names: prismatic joints in m, revolute joints in rad.
float64[] positions
# True when every joint lies within robot.limits.lower/upper.
bool within_limits
