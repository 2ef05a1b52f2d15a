"""Messages read into arrays and checked: joint states by name, stamps, input checks (no rclpy)."""
