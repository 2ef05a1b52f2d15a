"""The SCARA as data: one frozen description (DH chain, links, limits) loaded and checked
once (core/, no rclpy), its URDF and tree, and the node that publishes them."""
