"""Service-call and action helper of the SCARA suite (see call.sh); spins spin_once
(DESIGN §4)."""
from __future__ import annotations

import argparse
import math
import pathlib
import re
import signal
import sys
import time

from scara_runtime.cli import ArgumentParser


#: call.sh player ACTION: (the service's name under the player, its rosbag2_interfaces type)
PLAYER = {'pause': ('pause', 'Pause'), 'resume': ('resume', 'Resume'),
          'toggle': ('toggle_paused', 'TogglePaused'), 'is-paused': ('is_paused', 'IsPaused'),
          'next': ('play_next', 'PlayNext'), 'get-rate': ('get_rate', 'GetRate'),
          'rate': ('set_rate', 'SetRate'), 'seek': ('seek', 'Seek')}

#: call.sh recorder ACTION: a bag_recorder's services (rosbag2's names and types)
RECORDER = {'pause': ('pause', 'Pause'), 'resume': ('resume', 'Resume'),
            'is-paused': ('is_paused', 'IsPaused'), 'split': ('split_bagfile', 'SplitBagfile'),
            'snapshot': ('snapshot', 'Snapshot')}


#: call.sh lifecycle ACTION: get, or the transition's label (rcl_lifecycle's)
LIFECYCLE = ('get', 'configure', 'activate', 'deactivate', 'cleanup', 'shutdown')


ROOT = pathlib.Path(__file__).resolve().parents[1]


def _description(parser: argparse.ArgumentParser, args: argparse.Namespace):
    """The arm the suite runs, as launch.sh layers it: the installed config/scara.yaml, the
    --arm preset, then each --params-file; a bad one exits 2 saying why."""
    from ament_index_python.packages import get_package_share_directory
    from scara_description.arms import UnknownArm, arm_file
    from scara_description.core.description import ConfigError, load_description

    share = pathlib.Path(get_package_share_directory('scara_description')) / 'config'
    try:
        files = [str(share / 'scara.yaml')] + (
            [] if args.arm is None else [arm_file(args.arm, ROOT / 'config' / 'arms')]) + \
            list(args.params_file)
        return load_description(*files)
    except UnknownArm as error:
        parser.error(f'--arm {error}')
    except ConfigError as error:
        parser.error(str(error))


def tool_quaternion(description, gamma: float) -> tuple[float, float, float, float]:
    """The tool's orientation at tool angle ``gamma``: the seed's Rx(pi/2) Rz(gamma), any
    other arm's turn about its axis u (scara_kinematics.core.chain_kinematics)."""
    from scara_description.core.rotations import arm_quaternion, rotation_quaternion
    from scara_kinematics.core.model import kinematic_model

    model = kinematic_model(description)
    if model.chain is None:
        return arm_quaternion(gamma)
    return rotation_quaternion(model.chain.turn(gamma))


def _numbers(parser: argparse.ArgumentParser, where: str, text: list[str], count: int,
             what: str) -> list[float]:
    """``count`` numbers from ``text``, or exit 2 with one line: what ``where`` expected."""
    if len(text) != count:
        parser.error(f'{where}: expected {what}, got {len(text)}')
    values = []
    for word in text:
        try:
            values.append(float(word))
        except ValueError:
            parser.error(f'{where}: {word!r} is not a number (expected {what})')
    return values


def parse(argv: list[str]) -> argparse.Namespace:
    parser = ArgumentParser(
        prog='scripts/call.sh', description='Call the SCARA suite services over ROS 2.')
    parser.add_argument('--namespace', default='/scara', help='namespace (default /scara)')
    parser.add_argument('--timeout', type=float, default=10.0,
                        help='seconds to wait for the service and its answer (default 10)')
    parser.add_argument('--arm', metavar='NAME', help='the arm preset the suite runs '
                        '(config/arms/NAME.yaml, as launch.sh --arm): its joints and tool')
    parser.add_argument('--params-file', action='append', default=[], metavar='FILE',
                        help='the parameter files the suite runs with, as launch.sh\'s')
    commands = parser.add_subparsers(dest='command', required=True)
    fk = commands.add_parser('fk', help='forward kinematics: the joint positions in joint '
                             'order (m | rad; the seed: b1 theta2 theta3 b4)')
    fk.add_argument('q', nargs='*', metavar='Q')
    ik = commands.add_parser('ik', help='inverse kinematics: x y z (m) gamma (rad)')
    ik.add_argument('target', nargs='*', metavar='X')
    ik.add_argument('--seed', nargs='*', metavar='Q', default=None)
    ik.add_argument('--ignore-limits', action='store_true')
    jac = commands.add_parser('jacobian', help='Jacobian: the joint positions in joint order '
                              '(m | rad)')
    jac.add_argument('q', nargs='*', metavar='Q')
    goal = commands.add_parser(
        'trajectory', help='a follow_joint_trajectory goal through waypoints (Ctrl-C cancels)')
    goal.add_argument('--point', action='append', nargs='*', required=True,
                      metavar='T Q',
                      help='a waypoint: seconds from the start, then the joint positions '
                      '(m | rad, joint order); repeat for each')
    goal.add_argument('--goal-tolerance', type=float, default=0.0, metavar='TOL',
                      help='position tolerance at the end, every joint (default: the '
                      'controller\'s)')
    goal.add_argument('--goal-time', type=float, default=0.0, metavar='S',
                      help='seconds after the end to reach it (default: the controller\'s)')
    player = commands.add_parser(
        'player', help="a bag_player's controls (rosbag2's services): pause, resume, toggle, "
        'is-paused, next, get-rate, rate R, seek T (a bag time, s)')
    player.add_argument('action', choices=sorted(PLAYER))
    player.add_argument('value', nargs='?', type=float, help='the rate, or the bag time (s)')
    player.add_argument('--node', default='bag_player', help='the player (default bag_player)')
    recorder = commands.add_parser(
        'recorder', help="a bag_recorder's controls (rosbag2's services): pause, resume, "
        'is-paused, split (begin a new file), snapshot (in snapshot mode: write the buffer)')
    recorder.add_argument('action', choices=sorted(RECORDER))
    recorder.add_argument('--node', default='bag_recorder',
                          help='the recorder (default bag_recorder)')
    managed = commands.add_parser(
        'lifecycle', help="a managed node's lifecycle state (get) or a transition: configure, "
        'activate, deactivate, cleanup, shutdown')
    managed.add_argument('node', help='the node, in the namespace (e.g. '
                         'computed_torque_controller) or absolute')
    managed.add_argument('action', nargs='?', default='get', choices=LIFECYCLE)
    args = parser.parse_args(argv)
    if args.command in ('fk', 'jacobian', 'ik', 'trajectory'):
        args.description = _description(parser, args)
        names = list(args.description.joint_names)
        joints = f'{len(names)} joint positions ({" ".join(names)})'
        if args.command in ('fk', 'jacobian'):
            args.q = _numbers(parser, args.command, args.q, len(names), joints)
        if args.command == 'ik':
            args.target = _numbers(parser, 'ik', args.target, 4,
                                   '4 target values (x y z in m, gamma in rad)')
            if args.seed is not None:
                args.seed = _numbers(parser, 'ik --seed', args.seed, len(names), joints)
        if args.command == 'trajectory':
            args.point = [_numbers(parser, 'trajectory --point', point, 1 + len(names),
                                   f'T (s) and {joints}') for point in args.point]
    if args.command == 'player':
        wants = args.action in ('rate', 'seek')
        if wants != (args.value is not None):
            parser.error(f'player {args.action}: ' + (
                'expected a value' if wants else 'takes no value'))
        if wants and not math.isfinite(args.value):
            parser.error(f'player {args.action} {args.value}: expected a finite number')
    if args.command == 'lifecycle' and not re.fullmatch(
            r'/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*', args.node):
        parser.error(f'lifecycle {args.node!r}: expected a node name like '
                     'computed_torque_controller or /scara/computed_torque_controller')
    if not args.timeout > 0:
        parser.error(f'--timeout {args.timeout:g}: expected a positive number of seconds')
    if not args.namespace.startswith('/') or '//' in args.namespace:
        parser.error(f'--namespace {args.namespace!r}: expected an absolute name like /scara')
    values = sum((list(getattr(args, n, None) or []) for n in ('q', 'target', 'seed')), [])
    values += [v for p in getattr(args, 'point', None) or [] for v in p]
    if args.command == 'trajectory' and (args.goal_tolerance < 0 or args.goal_time < 0):
        parser.error('--goal-tolerance and --goal-time must be >= 0')
    if any(not math.isfinite(v) for v in values):
        parser.error('every value must be a finite number')
    return args


def _fmt(values) -> str:
    return '[' + ', '.join(f'{v: .6f}' for v in values) + ']'


def request_for(args: argparse.Namespace):
    from scara_interfaces.srv import ComputeFK, ComputeIK, ComputeJacobian

    if args.command in ('player', 'recorder'):
        import rosbag2_interfaces.srv

        name, type_name = (PLAYER if args.command == 'player' else RECORDER)[args.action]
        service_type = getattr(rosbag2_interfaces.srv, type_name)
        request = service_type.Request()
        if args.action == 'rate':
            request.rate = args.value
        elif args.action == 'seek':
            ns = round(args.value * 1e9)
            request.time.sec, request.time.nanosec = divmod(ns, 1_000_000_000)
        return service_type, f'{args.node}/{name}', request
    if args.command == 'fk':
        return ComputeFK, 'compute_fk', ComputeFK.Request(positions=args.q)
    if args.command == 'jacobian':
        return ComputeJacobian, 'compute_jacobian', ComputeJacobian.Request(positions=args.q)
    x, y, z, gamma = args.target
    request = ComputeIK.Request(ignore_limits=args.ignore_limits)
    request.pose.position.x, request.pose.position.y, request.pose.position.z = x, y, z
    o = request.pose.orientation
    o.x, o.y, o.z, o.w = tool_quaternion(args.description, gamma)
    if args.seed is not None:
        request.seed_positions = args.seed
    return ComputeIK, 'compute_ik', request


def show(command: str, response) -> None:
    if command in ('player', 'recorder'):  # the answer's fields (none for pause, resume)
        for field in response.get_fields_and_field_types():
            print(f'{field}: {getattr(response, field)}')
        return
    print(f'success: {response.success}')
    if response.message:
        print(f'message: {response.message}')
    if not response.success and command != 'ik':
        return
    if command == 'fk':
        p, o = response.pose.pose.position, response.pose.pose.orientation
        print(f'tool position (m):  {_fmt([p.x, p.y, p.z])}  in {response.pose.header.frame_id}')
        print(f'tool quaternion:    {_fmt([o.x, o.y, o.z, o.w])}  (x, y, z, w)')
        print(f'tool angle (rad):   {response.tool_angle:.6f}')
        for k, frame in enumerate(response.frames, start=1):
            q = frame.pose.position
            print(f'frame {k} origin (m): {_fmt([q.x, q.y, q.z])}')
    elif command == 'ik':
        print(f'error_code: {response.error_code}')
        if response.success:
            print(f'chosen: {_fmt(response.positions)}')
        for k, solution in enumerate(response.solutions):
            flag = 'within limits' if solution.within_limits else 'OUTSIDE limits'
            print(f'solution {k}: {_fmt(solution.positions)}  {flag}')
    else:
        print(f'J ({response.rows}x{response.cols}, rows vx vy vz wx wy wz, frame 0):')
        for r in range(response.rows):
            print('  ' + _fmt(response.data[r * response.cols:(r + 1) * response.cols]))
        print(f'manipulability: {response.manipulability:.6g}   condition number: '
              f'{response.condition_number:.6g}   near singular: {response.near_singular}')


def follow(args) -> int:
    """Send the goal, print its feedback and result; 0 only when it ends SUCCESSFUL."""
    import rclpy
    from control_msgs.action import FollowJointTrajectory
    from rclpy.action import ActionClient
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions
    from scara_runtime.services import ServiceTimeout
    from scara_runtime.messages.stamps import set_stamp
    from trajectory_msgs.msg import JointTrajectoryPoint

    goal = FollowJointTrajectory.Goal()
    goal.trajectory.joint_names = list(args.description.joint_names)
    for t, *q in args.point:
        point = JointTrajectoryPoint(positions=q)
        set_stamp(point.time_from_start, int(round(t * 1e9)))
        goal.trajectory.points.append(point)
    if args.goal_tolerance:
        from control_msgs.msg import JointTolerance
        goal.goal_tolerance = [JointTolerance(name=n, position=args.goal_tolerance)
                               for n in goal.trajectory.joint_names]
    set_stamp(goal.goal_time_tolerance, int(round(args.goal_time * 1e9)))
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)  # Ctrl-C: cancel first
    node = rclpy.create_node('scara_call')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    name = f'{args.namespace.rstrip("/")}/computed_torque_controller/follow_joint_trajectory'
    client = ActionClient(node, FollowJointTrajectory, name)

    # Ctrl-C sets a flag that the spin loops below turn into KeyboardInterrupt: raised by
    # Python wherever the main thread is, it could land inside rclpy's handling of a
    # feedback callback and be lost there (the goal then ran on to SUCCEEDED)
    interrupted: list[int] = []
    signal.signal(signal.SIGINT, lambda signum, frame: interrupted.append(signum))

    def spin_until(future, timeout, cancelling: bool = False):
        deadline = time.monotonic() + timeout
        while not future.done():
            if interrupted and not cancelling:
                raise KeyboardInterrupt
            if time.monotonic() > deadline:
                raise ServiceTimeout(f'{name} did not answer in {timeout:g} s')
            executor.spin_once(timeout_sec=0.05)

    def feedback(msg) -> None:
        f = msg.feedback
        print(f'feedback: desired {_fmt(f.desired.positions)}  error {_fmt(f.error.positions)}',
              flush=True)

    sent = None
    try:
        deadline = time.monotonic() + args.timeout
        while not client.server_is_ready():
            if interrupted:
                raise KeyboardInterrupt
            if time.monotonic() > deadline:
                raise ServiceTimeout(f'action {name} not available after {args.timeout:g} s')
            executor.spin_once(timeout_sec=0.05)
        sent = client.send_goal_async(goal, feedback_callback=feedback)
        spin_until(sent, args.timeout)
        handle = sent.result()
        if not handle.accepted:
            print('goal rejected')
            return 1
        result = handle.get_result_async()
        end = max(p[0] for p in args.point)
        spin_until(result, end + args.timeout)
    except ServiceTimeout as error:
        print(f'call.sh: {error}', file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        if sent is None:  # no goal sent yet: nothing to cancel
            return 130
        print('Ctrl-C: cancelling the goal', flush=True)
        try:
            # its feedback can come before its acceptance
            spin_until(sent, args.timeout, cancelling=True)
            handle = sent.result()
            if not handle.accepted:
                print('goal rejected')
                return 1
            cancelled = handle.cancel_goal_async()
            result = handle.get_result_async()
            spin_until(cancelled, args.timeout, cancelling=True)
            spin_until(result, args.timeout, cancelling=True)
        except ServiceTimeout as error:
            print(f'call.sh: {error}', file=sys.stderr)
            return 3
    finally:
        executor.shutdown()
    outcome = result.result()
    codes = {v: k for k, v in vars(FollowJointTrajectory.Result).items()
             if k.isupper() and isinstance(v, int)}
    states = {4: 'SUCCEEDED', 5: 'CANCELED', 6: 'ABORTED'}
    code = outcome.result.error_code
    print(f'status: {states.get(outcome.status, outcome.status)}')
    print(f'error_code: {code} ({codes.get(code, "?")})')
    if outcome.result.error_string:
        print(f'error_string: {outcome.result.error_string}')
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if outcome.status == 4 and code == 0 else 1


def lifecycle(args, executor, node) -> int:
    """The node's lifecycle state, after the transition asked for if any: 0 when it is
    done (or for get), 1 when the node refused it."""
    from lifecycle_msgs.srv import ChangeState, GetState
    from scara_runtime.services import call, wait_for_service

    name = args.node if args.node.startswith('/') else \
        f'{args.namespace.rstrip("/")}/{args.node}'
    done = True
    if args.action != 'get':
        client = node.create_client(ChangeState, f'{name}/change_state')
        wait_for_service(executor, client, args.timeout)
        request = ChangeState.Request()
        request.transition.label = args.action
        done = call(executor, client, request, args.timeout).success
        said = 'done' if done else "refused (the node's log says why)"
        print(f'{args.action}: {said}')
    client = node.create_client(GetState, f'{name}/get_state')
    wait_for_service(executor, client, args.timeout)
    state = call(executor, client, GetState.Request(), args.timeout).current_state
    print(f'state: {state.label} (id {state.id})')
    return 0 if done else 1


def main(argv: list[str]) -> int:
    args = parse(argv)
    if args.command == 'trajectory':
        return follow(args)
    # rclpy only now: --help and a usage error answer without it
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from scara_runtime.services import ServiceTimeout, call, wait_for_service

    rclpy.init()
    node = rclpy.create_node('scara_call')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        if args.command == 'lifecycle':
            return lifecycle(args, executor, node)
        service_type, name, request = request_for(args)
        client = node.create_client(service_type, f'{args.namespace.rstrip("/")}/{name}')
        wait_for_service(executor, client, args.timeout)
        response = call(executor, client, request, args.timeout)
    except ServiceTimeout as error:
        print(f'call.sh: {error}', file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        return 130
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    show(args.command, response)
    return 0 if getattr(response, 'success', True) else 1


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
