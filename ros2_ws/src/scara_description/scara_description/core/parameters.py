"""The parameters of state_publisher, declared once. No rclpy import here
(scara_runtime.parameter_schema). The robot's own, ``robot.*``, are
core.description.PARAMETERS: every node reads them."""
from __future__ import annotations

from scara_runtime.parameter_schema import DIAGNOSTICS, LIFECYCLE, NodeSchema, Parameter

STATE_PUBLISHER = NodeSchema('state_publisher', 'robot_description, /tf and /tf_static', (
    Parameter('publish_frequency', 'double', 20.0, '/tf rate', unit='Hz', low=0.1,
              high=1000.0),
    Parameter('frame_prefix', 'string', '', 'put before every frame name (e.g. arm1/)'),
    Parameter('base.parent_frame', 'string', '', 'a frame (e.g. world, not prefixed) to place '
              'the base in on /tf_static; empty: none'),
    Parameter('base.xyz', 'double[]', [0.0, 0.0, 0.0], 'the base frame\'s origin in '
              'base.parent_frame', unit='m', size=3),
    Parameter('base.rpy', 'double[]', [0.0, 0.0, 0.0], 'the base frame\'s turn in '
              'base.parent_frame, R = Rz(yaw) Ry(pitch) Rx(roll)', unit='rad', size=3),
    Parameter('robot_description', 'string', None, 'the URDF, generated from the robot.* '
              'parameters (read it; setting it is refused)', derived='robot.*'),
), (LIFECYCLE, DIAGNOSTICS))
