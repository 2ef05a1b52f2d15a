"""Control of the SCARA: the computed-torque law and its supervisor, trajectories and
reference profiles (core/, no rclpy), and the nodes that run them."""
