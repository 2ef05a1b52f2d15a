"""dynamics_server: inverse dynamics, M, C qd and g of the PRRP SCARA as a service.

    ros2 run scara_dynamics dynamics_server --ros-args \
        --params-file config/scara.yaml -r __ns:=/scara

Service compute_dynamics (scara_interfaces/srv/ComputeDynamics); backend per
request (closed_form | pinocchio) or from the ``backend`` parameter.
"""
from __future__ import annotations

from rclpy.node import Node
from scara_description.robot_parameters import declare_robot
from scara_interfaces.srv import ComputeDynamics
from scara_runtime.diagnostics import Diagnostics, ServiceStats
from scara_runtime.messages.checks import InputError, joint_vector
from scara_runtime.parameters import declare
from scara_runtime.services import serve
from scara_runtime.startup import run

from ..core.backends import BACKENDS, make_dynamics
from ..core.parameters import DYNAMICS_SERVER


class DynamicsServer(Node):
    """Thin adapter: request arrays to the chosen backend, results to the response."""

    def __init__(self, **options) -> None:  # options: rclpy Node's (context, ...)
        super().__init__('dynamics_server', **options)
        self.description = declare_robot(self)
        # built on first use: the generated model is compiled then (~0.6 s), not at start
        self.models = dict.fromkeys(BACKENDS)
        self.backend = declare(self, DYNAMICS_SERVER['backend'])
        self.diagnostics = Diagnostics(self)
        stats = ServiceStats('compute_dynamics')
        serve(self, ComputeDynamics, 'compute_dynamics', self.on_dynamics, stats)
        self.diagnostics.add('compute_dynamics', stats.check)
        self.get_logger().info(f'serving compute_dynamics (default backend {self.backend})')

    def on_dynamics(self, request: ComputeDynamics.Request,
                    response: ComputeDynamics.Response):
        backend = request.backend or self.backend
        try:
            if backend not in self.models:
                raise InputError(f'backend {backend!r}: unknown (expected '
                                 f'{" | ".join(sorted(self.models))})')
            q = joint_vector(request.positions, 'positions')
            qd = joint_vector(request.velocities, 'velocities')
            qdd = joint_vector(request.accelerations, 'accelerations')
        except InputError as error:
            response.success, response.message = False, str(error)
            return response
        model = self.models[backend]
        if model is None:
            model = self.models[backend] = make_dynamics(self.description, backend)
        mass = model.mass_matrix(q)
        coriolis = model.coriolis(q, qd)
        gravity = model.gravity(q)
        response.effort = (mass @ qdd + coriolis + gravity).tolist()
        response.mass_matrix = mass.reshape(-1).tolist()
        response.coriolis = coriolis.tolist()
        response.gravity = gravity.tolist()
        response.success = True
        response.message = f'computed by {backend}'
        return response


def main(args=None) -> int:
    return run(DynamicsServer, args)


if __name__ == '__main__':
    raise SystemExit(main())
