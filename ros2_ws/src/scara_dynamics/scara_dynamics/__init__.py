"""Dynamics of the PRRP SCARA: closed-form Euler-Lagrange model, Pinocchio twin (no rclpy)."""
