"""Kinematics of the PRRP SCARA: robot description, FK, IK, Jacobians (no rclpy)."""
