"""Dynamics of the SCARA: the closed-form Euler-Lagrange model, its Pinocchio twin,
identification and the torque-driven simulator (core/, no rclpy), and their nodes."""
