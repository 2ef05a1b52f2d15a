# One inverse-kinematics solution of the PRRP SCARA.
# Joint order [b1, theta2, theta3, b4]: b1, b4 in m; theta2, theta3 in rad.
float64[] positions
# True when every joint lies within robot.limits.lower/upper.
bool within_limits
