"""The description and its geometry (no rclpy)."""
