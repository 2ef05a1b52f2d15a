"""The SCARA suite for full ROS 2 installs (the pip runtime uses scripts/launch.sh).

    ros2 launch scara_bringup scara.launch.py [params_file:=MINE.yaml[,MORE.yaml...]]
        [arm:=NAME] [default_params:=true|false] [namespace:=/scara]
        [mode:=dynamic|kinematic] [profile:=sine|quintic|cartesian|hold]
        [record:=DIR] [deployment:=container|processes]
        [use_sim_time:=true|false] [lockstep:=true|false] [autostart:=true|false]
        [realtime_priority:=0..99] [cell:=FILE]

``params_file`` layers files on top of the installed config/scara.yaml (later
files win, as several --params-file do); ``arm:=NAME`` puts the installed preset
config/arms/NAME.yaml between them, as scripts/launch.sh --arm; ``default_params:=false``
starts from nothing, as scripts/launch.sh --no-default-params.

The same nodes and arguments as scripts/launch.sh; --duration and --log-dir
have their launch counterparts (Ctrl-C, ~/.ros/log). ``record`` runs
``ros2 bag record -s mcap`` on every topic of the namespace. ``use_sim_time:=true``
is scripts/launch.sh --sim-time (the simulator publishes /clock, every node runs on
it, the bag records /clock with --use-sim-time); ``lockstep:=true`` is --lockstep
(and implies use_sim_time). ``autostart:=false`` is --no-autostart: the managed nodes
wait, unconfigured, for a lifecycle manager (Nav2's lifecycle_manager, ros2 lifecycle).
``realtime_priority:=N`` is --realtime-priority N: the managed nodes' processes under
SCHED_FIFO at N on the wall clock (0, the default: the normal scheduler).
``cell:=FILE`` is scripts/launch.sh --cell FILE: every arm of the cell in one container,
each in its namespace (``namespace`` is not used), on one clock; ``record`` then takes
every topic (``ros2 bag record -a``).
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, GroupAction, OpaqueFunction
from launch.conditions import LaunchConfigurationEquals
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node, PushRosNamespace
from scara_bringup.suite import SUITE, layered_parameter_files  # as scripts/launch.py
from scara_control.core.parameters import REFERENCE
from scara_description.arms import arm_file
from scara_dynamics.core.parameters import SIMULATOR
from scara_runtime.parameter_schema import LIFECYCLE


def _suite(context):
    """The nodes, with the layered parameter files (known only once the arguments are)."""
    config = os.path.join(get_package_share_directory('scara_description'), 'config')
    arm = LaunchConfiguration('arm').perform(context)
    preset = [arm_file(arm, os.path.join(config, 'arms'))] if arm else []  # UnknownArm: why
    files = layered_parameter_files(
        os.path.join(config, 'scara.yaml'),
        preset + layered_parameter_files('', LaunchConfiguration('params_file').perform(
            context), use_default=False),
        LaunchConfiguration('default_params').perform(context).lower() == 'true')
    lockstep = LaunchConfiguration('lockstep').perform(context).lower() == 'true'
    sim_time = lockstep or LaunchConfiguration('use_sim_time').perform(context).lower() == 'true'
    parameters = [*files, {'mode': LaunchConfiguration('mode'),
                           'profile': LaunchConfiguration('profile'),
                           'use_sim_time': sim_time, 'clock.publish': sim_time,
                           'lockstep': lockstep,
                           'autostart': LaunchConfiguration('autostart').perform(
                               context).lower() == 'true',
                           'realtime_priority': int(
                               LaunchConfiguration('realtime_priority').perform(context))}]
    cell = LaunchConfiguration('cell').perform(context)
    if cell:  # every arm in one container, each in its own namespace (scara_container --cell)
        if LaunchConfiguration('deployment').perform(context) != 'container':
            raise RuntimeError('cell:=FILE: every arm runs in one container (not with '
                               'deployment:=processes)')
        return [Node(package='scara_bringup', executable='scara_container', output='screen',
                     arguments=['--nodes', ','.join(node.key for node in SUITE),
                                '--cell', os.path.abspath(cell)], parameters=parameters)]
    separate = [Node(package=node.package, executable=node.executable, output='screen',
                     parameters=parameters)
                for node in SUITE]
    container = Node(package='scara_bringup', executable='scara_container', output='screen',
                     arguments=['--nodes', ','.join(node.key for node in SUITE)],
                     parameters=parameters)
    return [GroupAction([
        PushRosNamespace(LaunchConfiguration('namespace')),
        GroupAction([container], condition=LaunchConfigurationEquals('deployment', 'container')),
        GroupAction(separate, condition=LaunchConfigurationEquals('deployment', 'processes')),
    ])]


def _record(context):
    """ros2 bag record of the namespace (and /clock, on ROS time, under simulated time)."""
    output = LaunchConfiguration('record').perform(context)
    if not output:
        return []
    namespace = LaunchConfiguration('namespace').perform(context)
    sim_time = 'true' in (LaunchConfiguration('use_sim_time').perform(context).lower(),
                          LaunchConfiguration('lockstep').perform(context).lower())
    cmd = ['ros2', 'bag', 'record', '-s', 'mcap', '-o', output, '--regex', namespace + '/.*']
    if sim_time:
        cmd = [*cmd[:-2], '--regex', f'({namespace}/.*|/clock)', '--use-sim-time']
    if LaunchConfiguration('cell').perform(context):  # a cell: every arm's namespace
        cmd = ['ros2', 'bag', 'record', '-s', 'mcap', '-o', output, '-a',
               *(['--use-sim-time'] if sim_time else [])]
    return [ExecuteProcess(cmd=cmd, output='screen')]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value='',
                              description='parameter files on top of config/scara.yaml, '
                              'comma-separated, later ones winning'),
        DeclareLaunchArgument('arm', default_value='',
                              description='an arm preset, config/arms/NAME.yaml (empty: the '
                              'seed)'),
        DeclareLaunchArgument('default_params', default_value='true',
                              choices=['true', 'false']),
        DeclareLaunchArgument('namespace', default_value='/scara'),
        # the simulator's modes and the reference's profiles, from their schemas
        DeclareLaunchArgument('mode', default_value=SIMULATOR['mode'].default,
                              choices=list(SIMULATOR['mode'].choices)),
        DeclareLaunchArgument('profile', default_value=REFERENCE['profile'].default,
                              choices=list(REFERENCE['profile'].choices)),
        DeclareLaunchArgument('record', default_value=''),
        DeclareLaunchArgument('deployment', default_value='container',
                              choices=['container', 'processes']),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              choices=['true', 'false']),
        DeclareLaunchArgument('lockstep', default_value='false', choices=['true', 'false']),
        DeclareLaunchArgument('autostart', default_value='true', choices=['true', 'false']),
        DeclareLaunchArgument('realtime_priority', default_value='0',
                              choices=[str(n) for n in range(
                                  LIFECYCLE['realtime_priority'].high + 1)]),
        DeclareLaunchArgument('cell', default_value='',
                              description='a cell of arms (config/cells/): every arm in one '
                              'container, each in its namespace, on one clock'),
        OpaqueFunction(function=_suite),
        OpaqueFunction(function=_record),
    ])
