"""kinematics_server: FK, IK and Jacobian services of the PRRP SCARA.

    ros2 run scara_kinematics kinematics_server --ros-args \
        --params-file config/scara.yaml -r __ns:=/scara

Services (relative names, so the namespace applies): compute_fk, compute_ik,
compute_jacobian. Every bad request is answered with success = false and a
message; none can stop the node. Live parameters (``ros2 param set`` applies
them from the next request): ``ik.orientation_tolerance``, ``ik.reach_tolerance``,
``ik.quaternion_tolerance``, ``singularity_threshold``; the robot is read-only.
"""
from __future__ import annotations

import dataclasses

from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from scara_description.core.rotations import quaternion_to_rotation
from scara_description.robot_parameters import declare_robot
from scara_interfaces.msg import JointSolution
from scara_interfaces.srv import ComputeFK, ComputeIK, ComputeJacobian
from scara_runtime.diagnostics import Diagnostics, ServiceStats
from scara_runtime.messages.checks import InputError, finite_vector3, joint_vector, unit_quaternion
from scara_runtime.messages.stamps import copy_stamp
from scara_runtime.parameters import LiveSettings, declare
from scara_runtime.services import serve
from scara_runtime.startup import run

from ..core.forward import forward, frames
from ..core.jacobian import condition_number, jacobian, manipulability, near_singular
from ..core.model import kinematic_model
from ..core.parameters import KINEMATICS_SERVER
from ..core import inverse as ik


@dataclasses.dataclass(frozen=True)
class KinematicsSettings:
    """The server's live settings (every one of them may be set while it runs)."""

    tolerances: ik.IKTolerances
    quaternion_tolerance: float
    singularity_threshold: float

    @classmethod
    def from_values(cls, values) -> 'KinematicsSettings':
        return cls(ik.IKTolerances(orientation=values['ik.orientation_tolerance'],
                                   reach=values['ik.reach_tolerance']),
                   values['ik.quaternion_tolerance'], values['singularity_threshold'])


class KinematicsServer(Node):
    """Thin adapter: request fields to arrays, the core, arrays to response fields."""

    def __init__(self, **options) -> None:  # options: rclpy Node's (context, ...)
        super().__init__('kinematics_server', **options)
        self.description = declare_robot(self)
        self.model = kinematic_model(self.description)
        self.frame_msgs = [PoseStamped() for _ in range(4)]  # frames 1..4, refilled per call
        for name in ('ik.orientation_tolerance', 'ik.reach_tolerance',
                     'ik.quaternion_tolerance', 'singularity_threshold'):
            declare(self, KINEMATICS_SERVER[name])
        self.settings = LiveSettings(self, ('ik.orientation_tolerance', 'ik.reach_tolerance',
                                            'ik.quaternion_tolerance', 'singularity_threshold'),
                                     KinematicsSettings.from_values)
        self.diagnostics = Diagnostics(self)
        for srv_type, name, callback in ((ComputeFK, 'compute_fk', self.on_fk),
                                         (ComputeIK, 'compute_ik', self.on_ik),
                                         (ComputeJacobian, 'compute_jacobian', self.on_jacobian)):
            stats = ServiceStats(name)
            serve(self, srv_type, name, callback, stats)
            self.diagnostics.add(name, stats.check)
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
        _fill_pose(response.pose, tool.position, tool.quaternion, base, stamp)
        # the four frame messages are reused: an answer is serialized as soon as the
        # callback returns, before the next request is taken
        for msg, frame in zip(self.frame_msgs, frames(self.model, q)):
            _fill_pose(msg, frame.position, frame.quaternion, base, stamp)
        response.frames = self.frame_msgs
        response.tool_angle = float(tool.gamma)
        response.success = True
        return response

    def on_ik(self, request: ComputeIK.Request, response: ComputeIK.Response):
        settings = self.settings.current
        pose = request.pose
        try:
            position = finite_vector3(pose.position.x, pose.position.y, pose.position.z,
                                      'position')
            o = pose.orientation
            quaternion = unit_quaternion(o.x, o.y, o.z, o.w, settings.quaternion_tolerance)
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
                            seed, request.ignore_limits, settings.tolerances)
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
        threshold = self.settings.current.singularity_threshold
        response.near_singular = near_singular(self.model, q, threshold)
        response.success = True
        return response


def _fill_pose(msg: PoseStamped, position, quaternion, frame_id: str, stamp) -> None:
    """Write a pose (m; quaternion x, y, z, w) in ``frame_id`` at ``stamp`` into an existing
    PoseStamped: building geometry_msgs objects costs ~10 us each in Python, the largest
    part of a compute_fk answer."""
    msg.header.frame_id = frame_id
    copy_stamp(msg.header.stamp, stamp)
    point, orientation = msg.pose.position, msg.pose.orientation
    point.x, point.y, point.z = (float(v) for v in position)
    orientation.x, orientation.y, orientation.z, orientation.w = (float(v) for v in quaternion)


def main(args=None) -> int:
    return run(KinematicsServer, args, executor='stream')


if __name__ == '__main__':
    raise SystemExit(main())
