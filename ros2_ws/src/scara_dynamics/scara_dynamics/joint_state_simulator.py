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
Starts at robot.initial_positions. Malformed messages are dropped with a
throttled warning; nothing a peer sends can crash it.
"""
from __future__ import annotations

import time

import numpy as np
from rclpy.node import Node
from scara_interfaces.msg import JointSetpoint
from scara_kinematics.checks import InputError
from scara_kinematics.joint_state import JointStateReader
from scara_kinematics.node_support import (PUBLISH_QOS, STREAM_QOS, StartupError, declare_choice,
                                           declare_float, declare_floats, declare_int,
                                           declare_robot, run, set_stamp, stamp_ns)
from scara_kinematics.throttled_log import ThrottledLog
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from .conversions import read_setpoint
from .loop_support import add_schedule
from .setpoints import SetpointBuffer
from .simulator import INTEGRATORS, JointSimulator, SimulatorSettings

CATCH_UP_LIMIT = 10_000  # periods integrated at most after a stall (~0.2 s of CPU)
MODES = ('dynamic', 'kinematic')


class JointStateSimulator(Node):
    """Thin adapter: effort commands in, the simulator core stepped, joint states out."""

    def __init__(self) -> None:
        super().__init__('joint_state_simulator')
        self.description = declare_robot(self)
        self.mode = declare_choice(self, 'mode', 'dynamic', MODES, 'what drives the arm')
        rate = declare_float(self, 'rate_hz', 1000.0, 'joint_states rate (Hz)', 1.0, 20000.0)
        self.command_timeout = declare_float(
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
                    self, 'friction.viscous', [0.0] * 4,
                    'viscous friction per joint (N*s/m | N*m*s/rad)', minimum=0.0)),
                coulomb=tuple(declare_floats(
                    self, 'friction.coulomb', [0.0] * 4,
                    'Coulomb friction per joint (N | N*m)', minimum=0.0)))
        except ValueError as error:
            raise StartupError(str(error)) from None
        self.command_timeout_ns = int(self.command_timeout * 1e9)
        self.simulator = JointSimulator(self.description, settings)
        self.period_ns = int(round(1e9 / rate))
        self.dt = self.period_ns * 1e-9
        self.reader = JointStateReader(self.description.joint_names)
        self.command = None  # (effort array, monotonic ns received)
        self.setpoints = SetpointBuffer()
        self.dropped = 0
        self.integrated_k = 0  # the tick the simulated state stands at
        self.log = ThrottledLog(self.get_logger())
        self.out = JointState()
        self.out.name = list(self.description.joint_names)
        self.out.header.frame_id = ''
        self.publisher = self.create_publisher(JointState, 'joint_states', PUBLISH_QOS)
        if self.mode == 'dynamic':
            self.create_subscription(Float64MultiArray, 'effort_command', self.on_command,
                                     STREAM_QOS)
        else:
            self.create_subscription(JointSetpoint, 'reference', self.on_setpoint, STREAM_QOS)
        self.schedule = add_schedule(self, self.period_ns, self.on_tick)
        self.get_logger().info(
            f'{self.mode} simulator at {rate:g} Hz ({settings.integrator}, '
            f'{settings.substeps} substep(s)), from q = {self.simulator.q.tolist()}')

    # -- inputs ---------------------------------------------------------------------------

    def warn(self, text: str) -> None:
        self.dropped += 1
        self.log.warning('drop', f'{text} ({self.dropped} dropped so far)')

    def on_command(self, msg: Float64MultiArray) -> None:
        data = msg.data
        if len(data) != 4:
            self.warn(f'effort_command dropped: {len(data)} values, expected 4 in joint order')
            return
        effort = np.array(data, dtype=float)
        if not np.isfinite(effort).all():
            self.warn(f'effort_command dropped: {effort.tolist()} is not finite')
            return
        self.command = (effort, time.monotonic_ns())

    def on_setpoint(self, msg: JointSetpoint) -> None:
        try:
            q, qd, qdd = read_setpoint(self.reader, msg)
        except InputError as error:
            self.warn(f'reference dropped: {error}')
            return
        self.setpoints.add(stamp_ns(msg.header.stamp), q, qd, qdd)

    # -- the loop -------------------------------------------------------------------------

    def on_tick(self, k: int) -> None:
        if not self.context.ok():
            return
        sim = self.simulator
        stamp = self.schedule.stamp_ns(k)
        if self.mode == 'kinematic':
            found = self.setpoints.at(stamp)
            if found is not None and found[1] <= self.command_timeout:
                q, qd, qdd = found[0]
            else:  # no recent setpoint: rest where it is
                q, qd, qdd = sim.q.copy(), np.zeros(4), np.zeros(4)
            sim.reset(q, qd)
            effort = sim.required_effort(q, qd, qdd)
        else:
            command = self.command
            fresh = (command is not None
                     and time.monotonic_ns() - command[1] <= self.command_timeout_ns)
            effort = sim.set_effort(command[0] if fresh else np.zeros(4))
            # every period since the last tick, also those a stall skipped: the
            # state published is always the state at its stamp (up to 10 s of them)
            steps = k - self.integrated_k
            if steps > CATCH_UP_LIMIT:
                self.log.warning('catch-up', f'stalled for {steps * self.dt:.1f} s: simulated '
                                 f'{CATCH_UP_LIMIT * self.dt:.1f} s of it')
                steps = CATCH_UP_LIMIT
            for _ in range(steps):
                if not sim.step(self.dt):
                    self.log.error('step', 'simulation step went non-finite: state kept')
                    break
            self.integrated_k = k
        self.publish(stamp, sim.q, sim.qd, effort)

    def publish(self, stamp: int, q, qd, effort) -> None:
        """One joint state stamped ``stamp`` (ns)."""
        out = self.out
        set_stamp(out.header.stamp, stamp)
        out.position = q.tolist()
        out.velocity = qd.tolist()
        out.effort = effort.tolist()
        self.publisher.publish(out)


def main(args=None) -> int:
    return run(JointStateSimulator, args, executor='stream')


if __name__ == '__main__':
    raise SystemExit(main())
