"""The SCARA suite for full ROS 2 installs (the pip runtime uses scripts/launch.sh).

    ros2 launch scara_dynamics scara.launch.py [params_file:=...] [namespace:=/scara]
        [mode:=dynamic|kinematic] [profile:=sine|quintic|cartesian|hold]
        [record:=DIR] [deployment:=container|processes]

The same nodes and arguments as scripts/launch.sh; --duration and --log-dir
have their launch counterparts (Ctrl-C, ~/.ros/log). ``record`` runs
``ros2 bag record -s mcap`` on every topic of the namespace.
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, GroupAction
from launch.conditions import IfCondition, LaunchConfigurationEquals
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node, PushRosNamespace
from scara_dynamics.nodes import SUITE  # the one node table (container, launch.sh, here)


def generate_launch_description():
    share = get_package_share_directory('scara_dynamics')
    params_file = LaunchConfiguration('params_file')
    namespace = LaunchConfiguration('namespace')
    overrides = {'mode': LaunchConfiguration('mode'),
                 'profile': LaunchConfiguration('profile')}
    separate = [Node(package=node.package, executable=node.executable, output='screen',
                     parameters=[params_file, overrides])
                for node in SUITE]
    container = Node(package='scara_dynamics', executable='scara_container', output='screen',
                     arguments=['--nodes', ','.join(node.key for node in SUITE)],
                     parameters=[params_file, overrides])
    return LaunchDescription([
        DeclareLaunchArgument('params_file',
                              default_value=os.path.join(share, 'config', 'scara.yaml')),
        DeclareLaunchArgument('namespace', default_value='/scara'),
        DeclareLaunchArgument('mode', default_value='dynamic',
                              choices=['dynamic', 'kinematic']),
        DeclareLaunchArgument('profile', default_value='sine',
                              choices=['sine', 'quintic', 'cartesian', 'hold']),
        DeclareLaunchArgument('record', default_value=''),
        DeclareLaunchArgument('deployment', default_value='container',
                              choices=['container', 'processes']),
        GroupAction([
            PushRosNamespace(namespace),
            GroupAction([container],
                        condition=LaunchConfigurationEquals('deployment', 'container')),
            GroupAction(separate,
                        condition=LaunchConfigurationEquals('deployment', 'processes')),
        ]),
        ExecuteProcess(
            cmd=['ros2', 'bag', 'record', '-s', 'mcap', '-o', LaunchConfiguration('record'),
                 '--regex', [namespace, '/.*']],
            condition=IfCondition(PythonExpression(["'", LaunchConfiguration('record'),
                                                    "' != ''"])),
            output='screen'),
    ])
