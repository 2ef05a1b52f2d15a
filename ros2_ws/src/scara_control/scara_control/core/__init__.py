"""The control core: law, supervisor, trajectories, profiles (no rclpy)."""
