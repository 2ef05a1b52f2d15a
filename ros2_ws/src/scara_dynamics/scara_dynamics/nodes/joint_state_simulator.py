"""joint_state_simulator: the simulated arm, standing in for the hardware (and for Simscape).

    ros2 run scara_dynamics joint_state_simulator --ros-args \
        --params-file config/scara.yaml -r __ns:=/scara [-p mode:=kinematic]

Publishes ``joint_states`` (sensor_msgs/JointState: name, position, velocity,
effort; header.stamp on the wall clock's grid of 1 / rate_hz) at ``rate_hz``, on
absolute deadlines run by its executor.
- mode ``dynamic``: integrates the forward dynamics under the newest
  ``effort_command`` (std_msgs/Float64MultiArray, joint order; clamped to the
  effort limits). A command older than ``command_timeout`` is a lost stream:
  ``command_timeout_action`` ``hold`` (default) brakes the arm where it was lost,
  gravity compensated, ``zero`` applies zero effort; each is said once, and once
  again when the stream is back. A command written longer than ``command_timeout``
  before it came (a cut link's backlog, judged by the middleware's source
  timestamp: core.command_age) is ignored, with a throttled warning. ``effort``
  reports the effort applied. After a
  stall of the process (its schedule skips ahead, with a throttled warning) the
  periods skipped are integrated too (up to 10 000 of them), under the effort of
  the tick that catches up (the holding brake, when on, acts at each of them): a
  state is always the state at its stamp.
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

The simulator as the clock (scara_runtime.sim_time.SimulationClock):
- ``clock.publish`` (false): publish ``/clock`` (rosgraph_msgs/Clock) each tick, before
  that tick's ``joint_states``; tick k is then simulated time k / rate_hz from 0, in
  every run, and ``command_timeout`` counts simulated time. Give the other nodes
  ``use_sim_time:=true``. With ``use_sim_time`` its own ROS clock is set at each tick,
  not from the /clock it hears (it does not subscribe: a wake per tick saved, and no
  other /clock publisher moves it).
- ``clock.real_time_factor`` (1.0; 0: as fast as it goes): simulated seconds per wall
  second. A machine too slow for it slows the simulation down; it never skips.
- ``lockstep`` (false; needs ``clock.publish``): tick k + 1 is integrated only once an
  ``effort_command`` answering tick k is in, so a controller that does not answer
  pauses the simulation instead of dropping the arm; a warning every
  ``lockstep_timeout`` (1 s of wall time) says what it waits for, and the joint state
  waiting for its answer is published again then (a controller that started since,
  replacing one that stopped, has never seen it). With ``lockstep_recorder`` (a bag
  recorder's node name) tick 0 also waits until that recorder records the loop's topics
  (scara_runtime.recording): the bag holds every tick from 0.
- ``~/set_pause`` (std_srvs/SetBool) pauses and resumes; ``~/step_simulation``
  (scara_interfaces/StepSimulation) runs exactly ``steps`` ticks while paused and
  answers, with the simulated time, once they are done. Both need ``clock.publish``.
Under ``use_sim_time`` without ``clock.publish`` the simulator ticks on the ROS clock
that someone else publishes.
In a cell of arms hosted in one container (``scara_container --cell``), the arms'
simulators share one clock (``share_clock``): the first publishes /clock, each tick steps
every arm; in lockstep it waits for every arm's controller, but for an arm whose controller
has left the graph (waited for one ``lockstep_timeout``, then excused until a publisher
of its effort_command is back); pausing, stepping or deactivating one pauses the cell.

Managed (scara_runtime.lifecycle; ``autostart`` true: configured and active at once).
Unless active it is paused: it publishes neither ``joint_states`` nor ``/clock``, and no
time passes for the arm (activated, it goes on from the state it stopped in);
``~/set_pause`` and ``~/step_simulation`` are refused until it is active.
"""
from __future__ import annotations

import re

import numpy as np
from rosgraph_msgs.msg import Clock
from scara_description.robot_parameters import declare_robot
from scara_interfaces.msg import JointSetpoint
from scara_interfaces.srv import StepSimulation
from scara_runtime.clock_setter import set_from_clock
from scara_runtime.diagnostics import Diagnostics, RateStats
from scara_runtime.input_wait import say_what_is_missing
from scara_runtime.intra_process import local_subscriptions, publish_values
from scara_runtime.lifecycle import ManagedNode
from scara_runtime.messages.checks import InputError
from scara_runtime.messages.joint_state import JointStateReader, read_setpoint
from scara_runtime.messages.stamps import set_stamp, stamp_ns
from scara_runtime.parameters import declare
from scara_runtime.qos import PUBLISH_QOS, STREAM_QOS
from scara_runtime.recording import RecorderWait
from scara_runtime.services import Deferred
from scara_runtime.sim_time import ClockShare, SharedClock, SimulationClock
from scara_runtime.startup import StartupError, run
from scara_runtime.stream_executor import (add_schedule, attach_schedule, ros_clock_ns,
                                           steady_clock_ns, uses_sim_time)
from scara_runtime.throttled_log import ThrottledLog
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool

from ..core.command_age import CommandAge
from ..core.parameters import SIMULATOR
from ..core.simulator import JointSimulator, SimulatorSettings
from ..core.simulator_loop import CATCH_UP_LIMIT, MeasurementNoise, SimulatorLoop


class JointStateSimulator(ManagedNode):
    """Thin adapter: effort commands in, the simulator loop core ticked, joint states out."""

    def __init__(self, **options) -> None:  # options: rclpy Node's (context, ...)
        super().__init__('joint_state_simulator', **options)
        self.description = declare_robot(self)
        mode = declare(self, SIMULATOR['mode'])
        rate = declare(self, SIMULATOR['rate_hz'])
        command_timeout = declare(self, SIMULATOR['command_timeout'])
        timeout_action = declare(self, SIMULATOR['command_timeout_action'])
        try:
            settings = SimulatorSettings(
                integrator=declare(self, SIMULATOR['integrator']),
                substeps=declare(self, SIMULATOR['substeps']),
                viscous=tuple(declare(self, SIMULATOR['friction.viscous'],
                                      self.description.viscous)),
                coulomb=tuple(declare(self, SIMULATOR['friction.coulomb'],
                                      self.description.coulomb)))
            self.noise = MeasurementNoise(
                *(declare(self, SIMULATOR[f'noise.{name}'])
                  for name in ('position', 'velocity', 'effort')),
                seed=declare(self, SIMULATOR['noise.seed']))
        except ValueError as error:
            raise StartupError(str(error)) from None
        self.simulator = JointSimulator(self.description, settings)
        period_ns = int(round(1e9 / rate))
        self.loop = SimulatorLoop(self.simulator, mode, period_ns, int(command_timeout * 1e9),
                                  timeout_action)
        self.lost_at: int | None = None  # the stamp at which the command stream was lost
        self.ages = CommandAge(int(command_timeout * 1e9))  # a partition's backlog refused
        own_clock = declare(self, SIMULATOR['clock.publish'])
        factor = declare(self, SIMULATOR['clock.real_time_factor'])
        lockstep = declare(self, SIMULATOR['lockstep'])
        lockstep_timeout = declare(self, SIMULATOR['lockstep_timeout'])
        if lockstep and mode != 'dynamic':
            raise StartupError('lockstep = true: needs mode dynamic (a kinematic simulator '
                               'follows the reference; no controller answers it)', 'lockstep',
                               self.get_fully_qualified_name())
        recorder = declare(self, SIMULATOR['lockstep_recorder'])
        for name, value, default in (('lockstep', lockstep, False),
                                     ('clock.real_time_factor', factor, 1.0)):
            if value != default and not own_clock:
                raise StartupError(f'{name} = {value}: needs clock.publish true (the '
                                   'simulator must own the clock to set its pace)', name,
                                   self.get_fully_qualified_name())
        self.recorder_wait = None
        if recorder:
            if not lockstep:
                raise StartupError(f'lockstep_recorder = {recorder!r}: needs lockstep true (only '
                                   'a lockstep tick 0 waits)', 'lockstep_recorder',
                                   self.get_fully_qualified_name())
            if not re.fullmatch(r'/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*',
                                recorder):
                raise StartupError(f'lockstep_recorder = {recorder!r}: expected a node name '
                                   'like bag_recorder or /scara/bag_recorder',
                                   'lockstep_recorder', self.get_fully_qualified_name())
            self.recorder_name = (recorder if recorder.startswith('/') else
                                  f'{self.get_namespace().rstrip("/")}/{recorder}')
        self.reader = JointStateReader(self.description.joint_names)
        self.dropped = 0
        self.log = ThrottledLog(self.get_logger())
        self.out = JointState()
        self.out.name = list(self.description.joint_names)
        self.out.header.frame_id = ''
        self.names = tuple(self.description.joint_names)  # (publish_values)
        self.last_state = None  # (stamp ns, q, qd, effort) of the last tick published
        self.publisher = self.create_publisher(JointState, 'joint_states', PUBLISH_QOS)
        self.command_topic = self.resolve_topic_name('effort_command')
        if recorder:
            self.recorder_wait = RecorderWait(self, self.recorder_name, [
                self.publisher.topic_name, self.resolve_topic_name('reference'),
                self.command_topic, self.resolve_topic_name('controller_state')])
        if mode == 'dynamic':
            self.create_subscription(Float64MultiArray, 'effort_command', self.on_command,
                                     STREAM_QOS).values_callback = self.on_command_values
        else:
            self.create_subscription(JointSetpoint, 'reference', self.on_setpoint, STREAM_QOS)
        say_what_is_missing(self, ['effort_command' if mode == 'dynamic' else 'reference'])
        self.create_service(SetBool, '~/set_pause', self.on_set_pause)
        self.create_service(StepSimulation, '~/step_simulation', self.on_step)
        self.clock_msg = Clock()
        self.clock_pub = None  # /clock's publisher: of the cell's first simulator only
        self.owns_clock = own_clock  # it steps a SimulationClock (its own, or a cell's)
        self.paused_by_request = False  # ~/set_pause's, apart from the lifecycle's pause
        self.diagnostics = Diagnostics(self)
        self.diagnostics.add('lifecycle', self.lifecycle_check)
        self.own_time = None
        if own_clock:
            self.clock_pub = self.create_publisher(Clock, '/clock', PUBLISH_QOS)
            if uses_sim_time(self):  # its ROS clock is set as it ticks, not heard back over
                # DDS: no wake of its own per tick (no /clock subscription), and another
                # /clock publisher cannot move it
                self._time_source.detach_node()
                self.own_time = set_from_clock([self._time_source])
            self.schedule = SimulationClock(
                period_ns, self.on_tick, real_time_factor=factor, lockstep=lockstep,
                lockstep_timeout_ns=int(lockstep_timeout * 1e9), on_wait=self.on_wait,
                ready=self.lockstep_ready, on_error=self.on_tick_error)
            self.schedule.pause()  # until activated
            attach_schedule(self, self.schedule)
            self.received_ns = lambda: self.schedule.now_ns  # commands age in simulated time
            pace = ('as fast as it goes' if factor == 0.0 else f'{factor:g}x real time')
            clocked = f', publishing /clock, {pace}' + (', lockstep' if lockstep else '')
        else:  # (with its own clock, the rate is the clock's: not judged on /diagnostics)
            rate_stats = RateStats(period_ns, ros_clock_ns(self),
                                   between_ticks=uses_sim_time(self))
            self.schedule = add_schedule(self, period_ns, self.on_tick, stats=rate_stats)
            self.diagnostics.add('rate', rate_stats.check)
            self.received_ns = steady_clock_ns(self)
            clocked = ', on the ROS clock' if uses_sim_time(self) else ''
        self.get_logger().info(
            f'{mode} simulator at {rate:g} Hz ({settings.integrator}, '
            f'{settings.substeps} substep(s){clocked}), from q = {self.simulator.q.tolist()}')
        self.start()

    # -- lifecycle (scara_runtime.lifecycle) ----------------------------------------------

    def activate_node(self) -> None:
        if self.owns_clock and not self.paused_by_request:
            self.schedule.resume()

    def deactivate_node(self) -> None:
        if self.owns_clock:
            self.schedule.pause()
        self.get_logger().info(f'inactive: paused at q = {np.round(self.simulator.q, 4).tolist()}')

    # -- the clock: lockstep, pause and step ----------------------------------------------

    def lockstep_ready(self) -> bool:
        """Lockstep's first tick: a controller, and the recorder asked for records."""
        return self.controller_matched() and (self.recorder_wait is None
                                              or self.recorder_wait.ready())

    def controller_matched(self) -> bool:
        """Lockstep's first tick: someone takes joint_states and publishes effort_command."""
        taken = (self.publisher.get_subscription_count() > 0
                 or local_subscriptions(self.publisher.topic_name) > 0)
        return taken and self.count_publishers(self.command_topic) > 0

    def on_wait(self, seconds: float) -> None:
        if (self.schedule.k > 0 and isinstance(self.schedule, ClockShare)
                and self.count_publishers(self.command_topic) == 0):
            self.schedule.excuse()  # a cell: the other arms go on without this one
            self.get_logger().warning(
                f'lockstep: no controller publishes {self.command_topic} any more: the cell '
                'goes on without this arm\'s answers (its command stream is lost, '
                f'command_timeout_action {self.loop.timeout_action}) until one is back')
            return
        recording = (self.recorder_wait.missing() if self.recorder_wait is not None
                     and self.schedule.k == 0 and self.controller_matched() else [])
        if recording:
            self.get_logger().warning(
                f'lockstep: waiting {seconds:.1f} s for {self.recorder_wait.recorder} to '
                f'record {", ".join(recording)} (is the recorder running?)')
            return
        what = ('a controller: a subscriber of joint_states and a publisher of '
                'effort_command' if self.schedule.k == 0 else
                f'an effort_command answering joint_states at '
                f'{self.schedule.now_ns * 1e-9:.3f} s')
        self.get_logger().warning(f'lockstep: waiting {seconds:.1f} s for {what} (is a '
                                  'controller running?)')
        if self.schedule.k > 0:  # a node started since has never seen them: again
            if self.clock_pub is not None:
                self.clock_pub.publish(self.clock_msg)
            self.publisher.publish(self.state_message())

    def on_tick_error(self, error: Exception) -> None:
        if self.context.ok():  # a publish racing shutdown fails harmlessly
            self.log.error('tick', f'loop step failed: {error!r}')

    def refused_without_clock(self, response):
        """The answer of pause and step when the simulator does not own the clock, or
        None when it does."""
        if self.owns_clock:
            return None
        response.success = False
        response.message = 'this simulator does not own the clock (clock.publish false)'
        return response

    def refused_inactive(self, response):
        """The answer of pause and step while the node is not active, or None."""
        if self.active:
            return None
        response.success = False
        response.message = (f'the simulator is {self.state_label}: paused by its lifecycle '
                            '(activate it first)')
        return response

    def on_set_pause(self, request, response):
        if self.refused_without_clock(response) or self.refused_inactive(response):
            return response
        self.paused_by_request = request.data
        if request.data:
            self.schedule.pause()
        else:
            self.schedule.resume()
        now = self.schedule.now_ns * 1e-9
        response.success = True
        response.message = f'{"paused" if request.data else "running"} at {now:.3f} s'
        self.get_logger().info(f'simulation {response.message}')
        return response

    def on_step(self, request, response):
        if self.refused_without_clock(response) or self.refused_inactive(response):
            return response
        answer = Deferred()

        def done(stamp: int) -> None:
            set_stamp(response.time, stamp)
            response.success = True
            response.message = f'{request.steps} tick(s) done'
            answer.answer(response)
        try:
            self.schedule.step(request.steps, done)
        except ValueError as error:
            set_stamp(response.time, self.schedule.now_ns)
            response.success = False
            response.message = f'step refused: {error}'
            return response
        return answer

    def drop(self, text: str) -> None:
        self.dropped += 1
        self.log.warning('drop', f'{text} ({self.dropped} dropped so far)')

    def on_command(self, msg: Float64MultiArray, info: dict) -> None:
        sent, received = info['source_timestamp'], info['received_timestamp']
        if not self.ages.accept(sent, received):
            self.log.warning('late', f'effort_command ignored: written '
                             f'{self.ages.late_ns(sent, received) * 1e-9:.3f} s before it came '
                             '(a cut link\'s backlog: computed for a state long gone; '
                             f'{self.ages.refused} ignored so far)')
            return
        self.take_command(msg.data)

    def on_command_values(self, effort) -> None:
        """A hosted controller's effort_command, as an array (runtime.intra_process:
        nothing is late in-process)."""
        self.take_command(effort)

    def take_command(self, effort) -> None:
        try:
            self.loop.on_command(effort, self.received_ns())
        except InputError as error:
            self.drop(f'effort_command dropped: {error}')
            return
        if self.owns_clock:
            self.schedule.answered()

    def on_setpoint(self, msg: JointSetpoint) -> None:
        try:
            q, qd, qdd = read_setpoint(self.reader, msg)
        except InputError as error:
            self.drop(f'reference dropped: {error}')
            return
        self.loop.add_setpoint(stamp_ns(msg.header.stamp), q, qd, qdd)

    def on_tick(self, k: int) -> None:  # the executor stops ticking at shutdown
        if not self.active:  # (with its own clock, the clock is paused instead)
            self.loop.hold_still(k)
            return
        stamp = self.schedule.stamp_ns(k)
        if isinstance(self.schedule, ClockShare) and self.schedule.excused and (
                self.count_publishers(self.command_topic) > 0):
            self.schedule.welcome()
            self.get_logger().info(f'lockstep: a controller publishes {self.command_topic} '
                                   'again: the cell waits for this arm\'s answers again')
        if self.owns_clock:  # before the joint state of its tick
            set_stamp(self.clock_msg.clock, stamp)
            if self.own_time is not None:
                self.own_time(self.clock_msg)
            if self.clock_pub is not None:
                self.clock_pub.publish(self.clock_msg)
        tick = self.loop.tick(k, stamp, self.received_ns())
        if tick.skipped:
            dt = self.loop.dt
            self.log.warning('catch-up', f'stalled for {(tick.skipped + CATCH_UP_LIMIT) * dt:.1f}'
                             f' s: simulated {CATCH_UP_LIMIT * dt:.1f} s of it')
        if tick.diverged:
            self.log.error('step', 'simulation step went non-finite: state kept')
        if tick.stream:
            self.on_stream(tick, stamp)
        q, qd, effort = self.noise.measure(tick) if self.noise.enabled else (
            tick.q, tick.qd, tick.effort)
        self.last_state = (stamp, q, qd, effort)
        # a hosted controller takes the arrays; the message is built for anyone else
        publish_values(self.publisher, (stamp, self.names, q, qd, effort), self.state_message)

    def state_message(self) -> JointState:
        """The last tick's joint state message (the one message object, filled again)."""
        stamp, q, qd, effort = self.last_state
        out = self.out
        set_stamp(out.header.stamp, stamp)
        out.position = q.tolist()
        out.velocity = qd.tolist()
        out.effort = effort.tolist()
        return out

    def on_stream(self, tick, stamp: int) -> None:
        """Said once when the effort_command stream is lost, once when it is back."""
        if tick.stream == 'lost':
            self.lost_at = stamp
            what = ('holding the arm where it is' if self.loop.timeout_action == 'hold'
                    else 'zero effort')
            self.get_logger().warning(
                f'effort_command stream lost (none for {self.loop.command_timeout_ns * 1e-9:g}'
                f' s): {what} at q = {np.round(tick.q, 4).tolist()}')
        else:
            gone = (stamp - self.lost_at) * 1e-9 if self.lost_at is not None else 0.0
            self.get_logger().info(f'effort_command stream back after {gone:.3f} s: '
                                   'applying the commands again')


def share_clock(simulators: list[JointStateSimulator]) -> None:
    """One clock for the simulators of a cell of arms hosted in one process (the container's
    ``--cell``): the first publishes /clock and every tick steps every arm, in order
    (runtime.sim_time.SharedClock); in lockstep a tick waits for every arm's controller.
    Those that do not own a clock are left alone; StartupError when the clocks differ."""
    owning = [s for s in simulators if s.owns_clock]
    if len(owning) < 2:
        return
    first = owning[0].schedule
    for other in owning[1:]:
        clock = other.schedule
        if (clock.period_ns, clock.real_time_factor, clock.lockstep) != (
                first.period_ns, first.real_time_factor, first.lockstep):
            raise StartupError(
                f'{other.get_fully_qualified_name()}: rate_hz, clock.real_time_factor and '
                f'lockstep differ from {owning[0].get_fully_qualified_name()}\'s (one clock '
                'steps the cell: its arms share them)')
    shared = SharedClock(first, [s.on_tick for s in owning],
                         [s.lockstep_ready for s in owning], [s.on_wait for s in owning])
    for i, simulator in enumerate(owning):
        if i:  # its own clock is not run, and /clock has one publisher
            simulator.rate_schedules.remove(simulator.schedule)
            simulator.destroy_publisher(simulator.clock_pub)
            simulator.clock_pub = None
        simulator.schedule = shared.member(i)
    pace = ' in lockstep (each tick waits for every arm\'s controller)' if first.lockstep else ''
    owning[0].get_logger().info(
        f'one clock for the cell: this simulator publishes /clock, and each tick steps '
        f'{len(owning)} arms ({", ".join(s.get_namespace() for s in owning)}){pace}')


def main(args=None) -> int:
    return run(JointStateSimulator, args)


if __name__ == '__main__':
    raise SystemExit(main())
