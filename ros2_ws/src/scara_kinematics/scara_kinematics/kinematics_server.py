"""kinematics_server: FK, IK and Jacobian services of the PRRP SCARA.

    ros2 run scara_kinematics kinematics_server --ros-args \
        --params-file config/scara.yaml -r __ns:=/scara

Services (relative names, so the namespace applies): compute_fk, compute_ik,
compute_jacobian. Every bad request is answered with success = false and a
message; none can stop the node.
"""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from scara_interfaces.msg import JointSolution
from scara_interfaces.srv import ComputeFK, ComputeIK, ComputeJacobian

from . import inverse as ik
from .checks import InputError, finite_vector3, joint_vector, unit_quaternion
from .forward import forward, frames
from .jacobian import condition_number, jacobian, manipulability, near_singular
from .messages import fill_pose_stamped
from .model import kinematic_model
from .node_support import declare_float, declare_robot, run
from .rotations import quaternion_to_rotation


class KinematicsServer(Node):
    """Thin adapter: request fields to arrays, the core, arrays to response fields."""

    def __init__(self) -> None:
        super().__init__('kinematics_server')
        self.description = declare_robot(self)
        self.model = kinematic_model(self.description)
        self.frame_msgs = [PoseStamped() for _ in range(4)]  # frames 1..4, refilled per call
        self.tolerances = ik.IKTolerances(
            orientation=declare_float(
                self, 'ik.orientation_tolerance', 1e-6,
                'accepted Frobenius distance of the pose rotation from Rx(pi/2) Rz(gamma)',
                0.0, 1.0),
            reach=declare_float(
                self, 'ik.reach_tolerance', 1e-9,
                'distance beyond the reach boundary still accepted (m)', 0.0, 0.01))
        self.quaternion_tolerance = declare_float(
            self, 'ik.quaternion_tolerance', 1e-6,
            'accepted | |q| - 1 | of a requested orientation', 0.0, 0.1)
        self.singularity_threshold = declare_float(
            self, 'singularity_threshold', 0.05,
            '|sin theta2| below which a configuration is near singular '
            '(det Jr = a2 sin theta2)', 0.0, 1.0)
        self.create_service(ComputeFK, 'compute_fk', self.on_fk)
        self.create_service(ComputeIK, 'compute_ik', self.on_ik)
        self.create_service(ComputeJacobian, 'compute_jacobian', self.on_jacobian)
        self.get_logger().info(
            f'serving compute_fk, compute_ik, compute_jacobian '
            f'({self.description.base_frame} -> {self.description.tool_frame})')

    def on_fk(self, request: ComputeFK.Request, response: ComputeFK.Response):
        try:
            q = joint_vector(request.positions, 'positions')
        except InputError as error:
            response.success, response.message = False, str(error)
            return response
        stamp = self.get_clock().now().to_msg()
        base = self.description.base_frame
        tool = forward(self.model, q)
        fill_pose_stamped(response.pose, tool.position, tool.quaternion, base, stamp)
        # the four frame messages are reused: an answer is serialized as soon as the
        # callback returns, before the next request is taken
        for msg, frame in zip(self.frame_msgs, frames(self.model, q)):
            fill_pose_stamped(msg, frame.position, frame.quaternion, base, stamp)
        response.frames = self.frame_msgs
        response.tool_angle = float(tool.gamma)
        response.success = True
        return response

    def on_ik(self, request: ComputeIK.Request, response: ComputeIK.Response):
        pose = request.pose
        try:
            position = finite_vector3(pose.position.x, pose.position.y, pose.position.z,
                                      'position')
            o = pose.orientation
            quaternion = unit_quaternion(o.x, o.y, o.z, o.w, self.quaternion_tolerance)
        except InputError as error:
            response.success, response.message = False, str(error)
            response.error_code = ComputeIK.Response.INVALID_GOAL_CONSTRAINTS
            return response
        seed = None
        if len(request.seed_positions):
            try:
                seed = joint_vector(request.seed_positions, 'seed_positions')
            except InputError as error:
                response.success, response.message = False, str(error)
                response.error_code = ComputeIK.Response.INVALID_ROBOT_STATE
                return response
        result = ik.inverse(self.model, position, quaternion_to_rotation(*quaternion),
                            seed, request.ignore_limits, self.tolerances)
        response.solutions = [
            JointSolution(positions=s.positions.tolist(), within_limits=s.within_limits)
            for s in result.solutions]
        response.success = result.success
        response.message = result.message
        if result.success:
            response.positions = result.chosen.tolist()
            response.error_code = ComputeIK.Response.SUCCESS
        else:
            # out of reach, orientation not of the arm's family, or none within limits
            response.error_code = ComputeIK.Response.NO_IK_SOLUTION
        return response

    def on_jacobian(self, request: ComputeJacobian.Request,
                    response: ComputeJacobian.Response):
        try:
            q = joint_vector(request.positions, 'positions')
        except InputError as error:
            response.success, response.message = False, str(error)
            return response
        j = jacobian(self.model, q)
        response.rows, response.cols = j.shape
        response.data = j.reshape(-1).tolist()
        response.manipulability = manipulability(self.model, q)
        response.condition_number = condition_number(self.model, q)
        response.near_singular = near_singular(self.model, q, self.singularity_threshold)
        response.success = True
        return response


def main(args=None) -> int:
    return run(KinematicsServer, args, executor='stream')


if __name__ == '__main__':
    raise SystemExit(main())
