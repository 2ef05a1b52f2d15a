"""joint_state_simulator: the simulated arm, standing in for the hardware (and for Simscape).

    ros2 run scara_dynamics joint_state_simulator --ros-args \
        --params-file config/scara.yaml -r __ns:=/scara [-p mode:=kinematic]

Publishes ``joint_states`` (sensor_msgs/JointState: name, position, velocity,
effort; header.stamp on the wall clock's grid of 1 / rate_hz) at ``rate_hz``, on
absolute deadlines run by its executor.
- mode ``dynamic``: integrates the forward dynamics under the newest
  ``effort_command`` (std_msgs/Float64MultiArray, joint order; clamped to the
  effort limits); a command older than ``command_timeout`` counts as zero.
  ``effort`` reports the effort applied. After a stall of the process (its
  schedule skips ahead, with a throttled warning) the periods skipped are
  integrated too (up to 10 000 of them), under the effort of the tick that
  catches up: a state is always the state at its stamp.
- mode ``kinematic``: follows ``reference`` (scara_interfaces/JointSetpoint)
  exactly: each tick publishes the setpoint of its stamp (the reference ticks
  on the same grid, two periods ahead; one that came late is carried by its
  own velocity and acceleration) and reports in ``effort`` the inverse-dynamics
  effort that motion needs (the seed's Part 6). Without a setpoint within
  ``command_timeout`` it rests where it is.
Friction defaults to robot.friction.*; ``noise.position``, ``noise.velocity`` and
``noise.effort`` (standard deviations per joint, default 0, ``noise.seed``) add
Gaussian noise to what is published, never to the simulated state, so that
identification can be tried as on hardware.
Starts at robot.initial_positions. Malformed messages are dropped with a
throttled warning; nothing a peer sends can crash it. What a tick does is
core.simulator_loop's; this node converts messages. Every parameter is read-only.
"""
from __future__ import annotations

import time

from rclpy.node import Node
from scara_interfaces.msg import JointSetpoint
from scara_kinematics.core.checks import InputError
from scara_kinematics.core.joint_state import JointStateReader, read_setpoint
from scara_kinematics.core.stamps import set_stamp, stamp_ns
from scara_kinematics.runtime.parameters import (declare_choice, declare_float, declare_floats,
                                                 declare_int, declare_robot)
from scara_kinematics.runtime.qos import PUBLISH_QOS, STREAM_QOS
from scara_kinematics.runtime.startup import StartupError, run
from scara_kinematics.runtime.stream_executor import add_schedule
from scara_kinematics.runtime.throttled_log import ThrottledLog
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ..core.simulator import INTEGRATORS, JointSimulator, SimulatorSettings
from ..core.simulator_loop import CATCH_UP_LIMIT, MODES, MeasurementNoise, SimulatorLoop


class JointStateSimulator(Node):
    """Thin adapter: effort commands in, the simulator loop core ticked, joint states out."""

    def __init__(self, **options) -> None:  # options: rclpy Node's (context, ...)
        super().__init__('joint_state_simulator', **options)
        self.description = declare_robot(self)
        mode = declare_choice(self, 'mode', 'dynamic', MODES, 'what drives the arm')
        rate = declare_float(self, 'rate_hz', 1000.0, 'joint_states rate (Hz)', 1.0, 20000.0)
        command_timeout = declare_float(
            self, 'command_timeout', 0.1,
            'an effort_command (or, kinematic mode, a reference) older than this (s) '
            'counts as absent: zero effort (or rest)', 1e-3, 3600.0)
        try:
            settings = SimulatorSettings(
                integrator=declare_choice(self, 'integrator', 'rk4', INTEGRATORS,
                                          'fixed-step integration scheme'),
                substeps=declare_int(self, 'substeps', 1, 'integration steps per period',
                                     1, 1000),
                viscous=tuple(declare_floats(
                    self, 'friction.viscous', self.description.viscous,
                    'viscous friction per joint (N*s/m | N*m*s/rad; default '
                    'robot.friction.viscous)', minimum=0.0)),
                coulomb=tuple(declare_floats(
                    self, 'friction.coulomb', self.description.coulomb,
                    'Coulomb friction per joint (N | N*m; default robot.friction.coulomb)',
                    minimum=0.0)))
            self.noise = MeasurementNoise(*(declare_floats(
                self, f'noise.{name}', [0.0] * 4,
                f'standard deviation of the noise on the published {name} ({unit}), 0: none',
                minimum=0.0) for name, unit in (('position', 'm | rad'),
                                                ('velocity', 'm/s | rad/s'),
                                                ('effort', 'N | N*m'))),
                seed=declare_int(self, 'noise.seed', 0, 'seed of the noise generator', 0,
                                 2 ** 31 - 1))
        except ValueError as error:
            raise StartupError(str(error)) from None
        self.simulator = JointSimulator(self.description, settings)
        period_ns = int(round(1e9 / rate))
        self.loop = SimulatorLoop(self.simulator, mode, period_ns, int(command_timeout * 1e9))
        self.reader = JointStateReader(self.description.joint_names)
        self.dropped = 0
        self.log = ThrottledLog(self.get_logger())
        self.out = JointState()
        self.out.name = list(self.description.joint_names)
        self.out.header.frame_id = ''
        self.publisher = self.create_publisher(JointState, 'joint_states', PUBLISH_QOS)
        if mode == 'dynamic':
            self.create_subscription(Float64MultiArray, 'effort_command', self.on_command,
                                     STREAM_QOS)
        else:
            self.create_subscription(JointSetpoint, 'reference', self.on_setpoint, STREAM_QOS)
        self.schedule = add_schedule(self, period_ns, self.on_tick)
        self.get_logger().info(
            f'{mode} simulator at {rate:g} Hz ({settings.integrator}, '
            f'{settings.substeps} substep(s)), from q = {self.simulator.q.tolist()}')

    def drop(self, text: str) -> None:
        self.dropped += 1
        self.log.warning('drop', f'{text} ({self.dropped} dropped so far)')

    def on_command(self, msg: Float64MultiArray) -> None:
        try:
            self.loop.on_command(msg.data, time.monotonic_ns())
        except InputError as error:
            self.drop(f'effort_command dropped: {error}')

    def on_setpoint(self, msg: JointSetpoint) -> None:
        try:
            q, qd, qdd = read_setpoint(self.reader, msg)
        except InputError as error:
            self.drop(f'reference dropped: {error}')
            return
        self.loop.add_setpoint(stamp_ns(msg.header.stamp), q, qd, qdd)

    def on_tick(self, k: int) -> None:  # the executor stops ticking at shutdown
        stamp = self.schedule.stamp_ns(k)
        tick = self.loop.tick(k, stamp, time.monotonic_ns())
        if tick.skipped:
            dt = self.loop.dt
            self.log.warning('catch-up', f'stalled for {(tick.skipped + CATCH_UP_LIMIT) * dt:.1f}'
                             f' s: simulated {CATCH_UP_LIMIT * dt:.1f} s of it')
        if tick.diverged:
            self.log.error('step', 'simulation step went non-finite: state kept')
        out = self.out
        set_stamp(out.header.stamp, stamp)
        q, qd, effort = self.noise.measure(tick) if self.noise.enabled else (
            tick.q, tick.qd, tick.effort)
        out.position = q.tolist()
        out.velocity = qd.tolist()
        out.effort = effort.tolist()
        self.publisher.publish(out)


def main(args=None) -> int:
    return run(JointStateSimulator, args)


if __name__ == '__main__':
    raise SystemExit(main())
