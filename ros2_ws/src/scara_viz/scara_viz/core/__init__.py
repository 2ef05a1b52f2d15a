"""The viewer's camera and framing (no rclpy)."""
