# State of the computed-torque controller for one control step.
# header.stamp is the stamp of the sensor_msgs/JointState this step answers.
std_msgs/Header header

uint8 MODE_TRACKING=0
# Safe output (watchdog: stale or non-finite input): zero effort or gravity hold.
uint8 MODE_SAFE=1
uint8 mode

# Order of every array below.
string[] joint_names
# Reference position q_d (m | rad), velocity (m/s | rad/s), acceleration (m/s^2 | rad/s^2).
float64[] reference
float64[] reference_velocity
float64[] reference_acceleration
# e = q_d - q (m | rad) and its rate de/dt = qdot_d - qdot (m/s | rad/s).
float64[] error
float64[] error_rate
# Effort split (N for prismatic, N*m for revolute joints):
# feedforward = M(q) qddot_d + C(q, qdot) qdot + g(q); feedback = M(q) (Kd de + Kp e).
float64[] feedforward_effort
float64[] feedback_effort
# Effort sent on effort_command, after saturation to robot.limits.effort.
float64[] commanded_effort
# True where the commanded effort was clipped to its limit.
bool[] saturated
