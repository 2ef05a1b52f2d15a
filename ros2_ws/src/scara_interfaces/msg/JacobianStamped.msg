# Geometric Jacobian of the tool at one joint state, in the base frame (frame 0).
# header.stamp is the stamp of the sensor_msgs/JointState it was computed from;
# header.frame_id is the base frame (robot.base_frame).
std_msgs/Header header
# Column order of the Jacobian (the robot's joint order).
string[] joint_names
# Matrix shape: 6 rows x 4 columns.
uint32 rows
uint32 cols
# J, row-major, rows (vx, vy, vz, wx, wy, wz), columns in joint_names order.
# Units: prismatic columns m/s per m/s (linear rows), revolute columns m/s per rad/s
# (linear rows) and rad/s per rad/s (angular rows).
float64[] data
# Time derivative dJ/dt (same shape and layout), from the state's velocities.
# Empty when the JointState carried no velocities.
float64[] data_dot
# Yoshikawa manipulability sqrt(det(Jr Jr^T)) = |det Jr| of the 4 independent task rows
# (the plane across u, the height along u, the turn about u; the seed: vx, vy, vz, wy,
# = a2 |sin theta2| (m)); 0 at a singularity.
float64 manipulability
# True when |det Jr| is below the node's singularity threshold times the arm's largest
# (the seed: |sin theta2| below it, as det Jr = a2 sin theta2).
bool near_singular
