"""reference_generator: the joint-space reference the controller tracks.

    ros2 run scara_control reference_generator --ros-args \
        --params-file config/scara.yaml -r __ns:=/scara [-p profile:=quintic ...]

Publishes ``reference`` (scara_interfaces/JointSetpoint: position, velocity,
acceleration; header.stamp = the time the setpoint is for, on the wall clock's grid
of 1 / rate_hz) at ``rate_hz``, each published ``publish_ahead`` before its stamp
(default two periods: a DDS hop between processes takes ~0.6 ms here, so the
setpoint is there before the joint state of that stamp).
Profiles (scara_control.core.profiles): ``sine`` (default, the seed's test),
``quintic`` (joint waypoints), ``cartesian`` (tool waypoints x, y, z, gamma by IK),
``excitation`` (the finite Fourier series for identification: ``excitation.harmonics``,
``excitation.base_frequency``, ``excitation.acceleration`` limits, ``excitation.scale``
of the limits it may use; periodic), ``hold``. A profile that
leaves the joint or velocity limits is refused at start, with when and which
joint. After a finite profile ends it holds its last point.
With the sine, ``sine.amplitude`` and ``sine.frequency`` are live: a new value is
checked over a whole period first (refused, with the time and the joint, if the
new sine would leave the limits) and followed from the next tick, on the same
clock (so the reference moves to the new curve at once). Every other
parameter is read-only.
With ``lockstep`` (under use_sim_time) the first setpoint waits for a subscriber, and
while the clock stands still (a simulation in lockstep waiting for its controller) a
subscriber that matches late gets the setpoints of that instant again, looked at every
second of the steady clock: a controller that matched after the recorder has not missed
the setpoints its answer waits for.
Managed (scara_runtime.lifecycle; ``autostart`` true: configured and active at once):
unless active it publishes nothing; its grid and profile clock go on meanwhile, so
once active again it publishes the setpoint of the time it is.
"""
from __future__ import annotations

import math

import numpy as np
from rclpy.clock import Clock, ClockType
from scara_description.robot_parameters import declare_robot
from scara_interfaces.msg import JointSetpoint
from scara_runtime.diagnostics import Diagnostics, RateStats
from scara_runtime.intra_process import local_subscriptions, publish_values
from scara_runtime.lifecycle import ManagedNode
from scara_runtime.messages.checks import float_array
from scara_runtime.messages.stamps import set_stamp
from scara_runtime.parameters import LiveSettings, declare
from scara_runtime.qos import PUBLISH_QOS
from scara_runtime.startup import run
from scara_runtime.stream_executor import add_schedule, ros_clock_ns, uses_sim_time
from scara_runtime.throttled_log import ThrottledLog

from ..core.excitation import series_condition
from ..core.parameters import REFERENCE
from ..core.profiles import ProfileError, checked_profile

ZERO = np.zeros(4)


class ReferenceGenerator(ManagedNode):
    """Thin adapter: the profile core sampled on a fixed-rate grid, JointSetpoint out."""

    def __init__(self, **options) -> None:  # options: rclpy Node's (context, ...)
        super().__init__('reference_generator', **options)
        self.description = declare_robot(self)
        name = declare(self, REFERENCE['profile'])
        rate = declare(self, REFERENCE['rate_hz'])
        start = declare(self, REFERENCE['start_positions'], self.description.initial_positions)
        sine = name == 'sine'
        declare(self, REFERENCE['sine.amplitude'], live=sine)
        declare(self, REFERENCE['sine.frequency'], live=sine)
        options = {}
        if name in ('quintic', 'cartesian'):
            options['waypoints'] = declare(self, REFERENCE[f'{name}.waypoints'])
            options['durations'] = declare(self, REFERENCE[f'{name}.durations'])
        if name == 'excitation':
            for option in ('harmonics', 'base_frequency', 'acceleration', 'scale'):
                options[option] = declare(self, REFERENCE[f'excitation.{option}'])
        self.period_ns = int(round(1e9 / rate))
        self.dt = self.period_ns * 1e-9

        def build(values):
            """The profile, checked on the publishing grid (ProfileError is a ValueError)."""
            return checked_profile(
                name, self.description, self.dt, start, amplitude=float_array(
                    'sine.amplitude', values['sine.amplitude']),
                frequency=values['sine.frequency'], **options)
        self.profile = LiveSettings(self, ('sine.amplitude', 'sine.frequency'), build)
        self.last = None
        self.log = ThrottledLog(self.get_logger())
        self.out = JointSetpoint()
        self.out.name = list(self.description.joint_names)
        self.names = tuple(self.description.joint_names)  # (publish_values)
        self.publisher = self.create_publisher(JointSetpoint, 'reference', PUBLISH_QOS)
        lead = declare(self, REFERENCE['publish_ahead'], 2.0 / rate)
        lockstep = declare(self, REFERENCE['lockstep'])
        self.diagnostics = Diagnostics(self)
        self.ros_now = ros_clock_ns(self)
        # (on simulated time its clock is the simulator's: judged between its ticks)
        rate_stats = RateStats(self.period_ns, self.ros_now, between_ticks=uses_sim_time(self))
        self.schedule = add_schedule(self, self.period_ns, self.on_tick, int(lead * 1e9),
                                     ready=self.subscribed if lockstep else None,
                                     stats=rate_stats)
        self.diagnostics.add('rate', rate_stats.check)
        # lockstep: the setpoints published at the clock's current instant, re-sent while
        # it stands still when a subscriber matches that may have missed them
        self.window: list[tuple[int, np.ndarray, np.ndarray, np.ndarray]] | None = \
            [] if lockstep else None
        self.window_at: int | None = None
        self.window_matched = 0
        if lockstep:
            self.create_timer(1.0, self.resend_window,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.diagnostics.add('lifecycle', self.lifecycle_check)
        duration = self.profile.current.duration
        length = ('periodic' if sine else
                  f'{self.profile.current.approach:g} s to the start, then periodic, '
                  f'{self.profile.current.period:g} s' if name == 'excitation' else
                  f'{duration:g} s, then holds' if math.isfinite(duration) and duration > 0
                  else 'constant')
        if name == 'excitation':
            length += (', regressor condition number '
                       f'{series_condition(self.description, self.profile.current.series):.3g}')
        self.get_logger().info(f'{name} reference at {rate:g} Hz ({length})')
        self.start()

    def matched(self) -> int:
        return (self.publisher.get_subscription_count()
                + local_subscriptions(self.publisher.topic_name))

    def subscribed(self) -> bool:
        return self.matched() > 0

    def resend_window(self) -> None:
        """Lockstep, every second of the steady clock: while the clock stands at the
        instant the last setpoints were published for, a subscriber matched since gets
        them again (the others get a copy of what they have: same stamps, same values)."""
        if not self.window or not self.active:
            return
        if self.ros_now() != self.window_at:
            return  # the clock moved on: nobody waits for these
        matched = self.matched()
        if matched <= self.window_matched:
            return
        self.window_matched = matched
        out = JointSetpoint(name=self.out.name)
        for stamp, q, qd, qdd in self.window:
            set_stamp(out.header.stamp, stamp)
            out.position, out.velocity, out.acceleration = q.tolist(), qd.tolist(), qdd.tolist()
            self.publisher.publish(out)
        self.get_logger().info(f'lockstep: {matched} subscriber(s) now, the clock still at '
                               f't = {self.window_at * 1e-9:.3f} s: its {len(self.window)} '
                               'setpoints sent again')

    def on_tick(self, k: int) -> None:  # the executor stops ticking at shutdown
        if not self.active:
            return
        try:
            q, qd, qdd = self.profile.current.sample(k * self.dt)
            self.last = q
        except ProfileError as error:  # not expected after check_profile; hold, never crash
            self.log.error('profile', f'{error}: holding the last setpoint')
            if self.last is None:
                return
            q, qd, qdd = self.last, ZERO, ZERO
        stamp = self.schedule.stamp_ns(k)
        # a hosted controller takes the arrays; the message is built for anyone else
        publish_values(self.publisher, (stamp, self.names, q, qd, qdd),
                       lambda: self.message(stamp, q, qd, qdd))
        if self.window is not None:
            now = self.ros_now()
            if now != self.window_at:
                self.window.clear()
                self.window_at, self.window_matched = now, self.matched()
            self.window.append((stamp, q, qd, qdd))

    def message(self, stamp: int, q, qd, qdd) -> JointSetpoint:
        """The setpoint message of one tick (the one message object, filled again)."""
        out = self.out
        set_stamp(out.header.stamp, stamp)
        out.position, out.velocity, out.acceleration = q.tolist(), qd.tolist(), qdd.tolist()
        return out


def main(args=None) -> int:
    return run(ReferenceGenerator, args)


if __name__ == '__main__':
    raise SystemExit(main())
