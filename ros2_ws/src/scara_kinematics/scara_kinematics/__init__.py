"""Kinematics of the SCARA: FK, all-solution IK, Jacobians and setpoints in time
(core/, no rclpy), and the nodes that serve them."""
