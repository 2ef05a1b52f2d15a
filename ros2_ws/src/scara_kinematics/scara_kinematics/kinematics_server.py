"""kinematics_server: FK, IK and Jacobian services of the PRRP SCARA.

    ros2 run scara_kinematics kinematics_server --ros-args \
        --params-file config/scara.yaml -r __ns:=/scara
"""
from __future__ import annotations

from rclpy.node import Node
from scara_interfaces.srv import ComputeFK

from .checks import InputError, joint_vector
from .forward import forward, frames
from .messages import pose_stamped
from .model import kinematic_model
from .node_support import declare_robot, run


class KinematicsServer(Node):
    """Thin adapter: request fields to arrays, the core, arrays to response fields."""

    def __init__(self) -> None:
        super().__init__('kinematics_server')
        self.description = declare_robot(self)
        self.model = kinematic_model(self.description)
        self.create_service(ComputeFK, 'compute_fk', self.on_fk)
        self.get_logger().info(
            f'serving compute_fk for {self.description.base_frame} -> '
            f'{self.description.tool_frame}')

    def on_fk(self, request: ComputeFK.Request, response: ComputeFK.Response):
        try:
            q = joint_vector(request.positions, 'positions')
        except InputError as error:
            response.success = False
            response.message = str(error)
            return response
        stamp = self.get_clock().now().to_msg()
        base = self.description.base_frame
        tool = forward(self.model, q)
        response.pose = pose_stamped(tool.position, tool.quaternion, base, stamp)
        response.frames = [pose_stamped(f.position, f.quaternion, base, stamp)
                           for f in frames(self.model, q)]
        response.tool_angle = float(tool.gamma)
        response.success = True
        return response


def main(args=None) -> int:
    return run(KinematicsServer, args)


if __name__ == '__main__':
    raise SystemExit(main())
