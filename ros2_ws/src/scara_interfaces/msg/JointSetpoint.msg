# A joint-space setpoint: position, velocity and acceleration, mutually consistent.
# header.stamp is the time the setpoint is meant for.
std_msgs/Header header
# Joint names, the order of the arrays below.
string[] name
# m (prismatic) or rad (revolute)
float64[] position
# m/s or rad/s
float64[] velocity
# m/s^2 or rad/s^2
float64[] acceleration
