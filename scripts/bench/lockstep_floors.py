"""What bounds the lockstep real-time factor: two floors, timed in the run they bound.

- **The work floor** (either deployment): the work a tick cannot do without, timed
  offline on the suite's own code: one RK4 step of the simulator, the reference's
  sample, the control law, and the CDR encoding and MCAP writing of the tick's five
  recorded messages (/clock, joint_states, reference, effort_command, controller_state).
  1 ms over their sum is the fastest any lockstep loop with this code could run if
  everything else (building messages, delivering them, the executor, the supervisor,
  diagnostics) cost nothing.
- **The middleware floor** (processes): four processes that make the processes
  deployment's DDS traffic of a tick and do nothing else: a "simulator" writes /clock
  and joint_states and waits for the effort; a "controller" hears /clock, the
  reference and joint_states and answers each state with effort_command and
  controller_state; a "reference" answers each /clock; a "recorder" takes all five.
  Ten deliveries a tick, the suite's QoS and message types, bytes written and taken
  raw, one lean wait loop per process (a wait set of its subscriptions). The rate it
  reaches is what rclpy over this machine's Fast DDS allows four processes in
  lockstep before any of the suite's work.

    python scripts/bench/lockstep_floors.py ROLE TICKS   (a middleware-floor process)
"""
from __future__ import annotations

import json
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'scara.yaml'
ROLES = ('recorder', 'reference', 'controller', 'simulator')
WARM_UP = 500  # ticks before the middleware floor is timed
WAIT_NS = 1_000_000_000  # a process that hears nothing for this long is done
START_S = 60.0  # discovery's limit


def _tick_messages(description):
    """The five messages a tick records, filled as the nodes fill them (4 joints)."""
    from rosgraph_msgs.msg import Clock
    from scara_interfaces.msg import ControllerState, JointSetpoint
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    names, values = list(description.joint_names), [0.1, 0.2, 0.3, 0.4]
    state = JointState(name=names, position=values, velocity=values, effort=values)
    setpoint = JointSetpoint(name=names, position=values, velocity=values,
                             acceleration=values)
    effort = Float64MultiArray(data=values)
    answer = ControllerState(joint_names=names, saturated=[False] * 4)
    for field in ('reference', 'reference_velocity', 'reference_acceleration', 'error',
                  'error_rate', 'feedforward_effort', 'feedback_effort',
                  'commanded_effort'):
        setattr(answer, field, values)
    return {'/clock': Clock(), '/scara/joint_states': state, '/scara/reference': setpoint,
            '/scara/effort_command': effort, '/scara/controller_state': answer}


def work_floor() -> dict:
    """Microseconds of each piece of a tick's unavoidable work (run.per_call_us: the best
    of several runs); the pieces that depend on time take the next tick's."""
    import itertools

    import numpy as np
    from run import per_call_us
    from scara_dynamics.core.backends import make_dynamics
    from scara_control.core.control_law import ComputedTorqueLaw
    from scara_control.core.profiles import SineProfile
    from scara_dynamics.core.simulator import JointSimulator, SimulatorSettings
    from scara_description.core.description import load_description
    from scara_runtime.bag.mcap_writer import BagWriter
    from scara_runtime.cdr import encoder

    description = load_description(str(CONFIG))
    simulator = JointSimulator(description, SimulatorSettings('rk4'))
    simulator.reset([0.2, 0.3, 0.2, 0.1], [0.1, 0.5, -0.3, 0.0])
    simulator.set_effort([0.0, 0.0, 0.0, -4.903325])  # the quill held: no stop is hit
    law = ComputedTorqueLaw(make_dynamics(description, 'closed_form'), [100.0] * 4,
                            [20.0] * 4, description.effort_limit)
    profile = SineProfile(np.zeros(4), np.full(4, 0.2), 0.5)
    q, qd = np.array([0.2, 0.3, 0.2, 0.1]), np.array([0.1, 0.5, -0.3, 0.0])
    messages = _tick_messages(description)
    encoders = [(encoder(type(msg)), msg) for msg in messages.values()]
    data = [(topic, encode(msg)) for topic, (encode, msg) in zip(messages, encoders)]
    ticks = itertools.count()
    pieces = {
        'rk4_step_us': per_call_us(lambda: simulator.step(1e-3)),
        'reference_sample_us': per_call_us(lambda: profile.sample(next(ticks) * 1e-3)),
        'control_law_us': per_call_us(lambda: law.compute(q, qd, q, qd, qd)),
        'cdr_encode_5_us': per_call_us(lambda: [encode(msg) for encode, msg in encoders]),
    }
    with tempfile.TemporaryDirectory(prefix='bench-floor-') as workdir:
        bag = BagWriter(pathlib.Path(workdir) / 'bag')
        for topic, msg in messages.items():
            bag.add_topic(topic, type(msg).__name__, '', [])

        def write() -> None:
            stamp = next(ticks) * 1000
            for topic, payload in data:
                bag.write(topic, payload, stamp, stamp)
        pieces['mcap_write_5_us'] = per_call_us(write)
        bag.close()
    total = sum(pieces.values())
    return {**pieces, 'tick_us': total, 'real_time_factor': 1e3 / total}


def middleware_floor(ticks: int = 20_000) -> dict:
    """The four processes of the module docstring, ``ticks`` timed after a warm-up."""
    command = [sys.executable, __file__]
    others = [subprocess.Popen([*command, role, str(ticks)], stdout=subprocess.PIPE,
                               text=True) for role in ROLES[:-1]]
    try:
        simulator = subprocess.run([*command, 'simulator', str(ticks)], capture_output=True,
                                   text=True, timeout=120 + ticks * 0.01)
    finally:
        for process in others:  # each stops a second after the simulator's last tick
            try:
                process.wait(2 * START_S)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
    if simulator.returncode != 0:
        raise RuntimeError(f'middleware floor: {simulator.stderr.strip()}')
    result = json.loads(simulator.stdout.splitlines()[-1])
    cpu = {'simulator': result.pop('cpu_s')}
    for role, process in zip(ROLES, others):
        lines = process.stdout.read().splitlines()
        if process.returncode != 0 or not lines:
            raise RuntimeError(f'middleware floor: the {role} failed ({process.returncode})')
        cpu[role] = json.loads(lines[-1])['cpu_s']
    result['cpu_us_per_tick'] = {role: seconds / ticks * 1e6 for role, seconds in cpu.items()}
    result['cpu_us_per_tick_total'] = sum(result['cpu_us_per_tick'].values())
    return result


def _role(role: str, ticks: int) -> int:
    """One middleware-floor process: its DDS traffic, then its CPU over the timed ticks."""
    import rclpy
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
    from scara_description.core.description import load_description
    from scara_runtime.cdr import encoder
    from scara_runtime.qos import ANSWERED_QOS, PUBLISH_QOS, STREAM_QOS

    messages = _tick_messages(load_description(str(CONFIG)))
    payload = {topic: encoder(type(msg))(msg) for topic, msg in messages.items()}
    writes = {'simulator': ('/clock', '/scara/joint_states'),
              'controller': ('/scara/effort_command', '/scara/controller_state'),
              'reference': ('/scara/reference',), 'recorder': ()}[role]
    hears = {'simulator': ('/scara/effort_command',),
             'controller': ('/clock', '/scara/reference', '/scara/joint_states'),
             'reference': ('/clock',), 'recorder': tuple(messages)}[role]
    readers = {'/clock': 3, '/scara/joint_states': 2, '/scara/reference': 2,
               '/scara/effort_command': 2, '/scara/controller_state': 1}
    rclpy.init()
    node = rclpy.create_node(f'floor_{role}')
    publishers = {topic: node.create_publisher(type(messages[topic]), topic, PUBLISH_QOS)
                  for topic in writes}
    subscriptions = [(topic, node.create_subscription(
        type(messages[topic]), topic, lambda _: None,
        ANSWERED_QOS if role == 'recorder' or topic == '/scara/joint_states' else STREAM_QOS,
        raw=True)) for topic in hears]
    wait_set = _rclpy.WaitSet(len(subscriptions), 0, 0, 0, 0, 0, node.context.handle)

    def heard(timeout_ns: int) -> list[str]:
        wait_set.clear_entities()
        for _, sub in subscriptions:
            wait_set.add_subscription(sub.handle)
        wait_set.wait(timeout_ns)
        taken = []
        for topic, sub in subscriptions:
            while sub.handle.take_message(sub.msg_type, True) is not None:
                taken.append(topic)
        return taken

    deadline = time.monotonic() + START_S
    while any(p.get_subscription_count() < readers[t] for t, p in publishers.items()):
        if time.monotonic() > deadline:
            print(f'{role}: its readers never came', file=sys.stderr)
            return 1
        time.sleep(0.05)
    write = {topic: p.handle.publish_raw for topic, p in publishers.items()}
    if role != 'simulator':  # answer until the simulator has stopped for WAIT_NS
        started, count, last = None, 0, time.monotonic()
        while node.context.ok():  # SIGINT or SIGTERM shuts it down
            taken = heard(WAIT_NS)
            if taken:
                last = time.monotonic()
            elif started is not None or time.monotonic() - last > START_S:
                break
            for topic in taken:
                if topic == '/scara/joint_states' or (role == 'reference'
                                                      and topic == '/clock'):
                    for out in writes:
                        write[out](payload[out])
                count += topic == '/clock'
                if count == WARM_UP and started is None:
                    started = time.process_time()
        if started is None:
            print(f'{role}: the simulator never ticked', file=sys.stderr)
            return 1
        print(json.dumps({'cpu_s': time.process_time() - started}))
        return 0
    time.sleep(1.0)  # every reader's side matched too (discovery is two-way)
    clock, state = write['/clock'], write['/scara/joint_states']

    def answered() -> bool:
        deadline = time.monotonic_ns() + WAIT_NS
        while (left := deadline - time.monotonic_ns()) > 0:
            if '/scara/effort_command' in heard(left):
                return True
        return False

    k = 0
    while k < WARM_UP + ticks:
        if k == WARM_UP:
            wall, cpu = time.perf_counter(), time.process_time()
        clock(payload['/clock'])
        state(payload['/scara/joint_states'])
        if answered():
            k += 1
        elif k >= WARM_UP:  # in the warm-up, a first answer lost to matching is sent again
            print(f'simulator: no effort for tick {k} within 1 s', file=sys.stderr)
            return 1
    wall = time.perf_counter() - wall
    print(json.dumps({'ticks': ticks, 'wall_s': wall, 'real_time_factor': ticks * 1e-3 / wall,
                      'cpu_s': time.process_time() - cpu}))
    return 0


if __name__ == '__main__':
    sys.exit(_role(sys.argv[1], int(sys.argv[2])))
