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

#: (package, executable, node name) of every node, in the container's order.
NODES = [
    ('scara_dynamics', 'reference_generator', 'reference'),
    ('scara_dynamics', 'joint_state_simulator', 'simulator'),
    ('scara_dynamics', 'computed_torque_controller', 'controller'),
    ('scara_kinematics', 'jacobian_publisher', 'jacobian'),
    ('scara_kinematics', 'kinematics_server', 'kinematics'),
    ('scara_dynamics', 'dynamics_server', 'dynamics'),
]


def generate_launch_description():
    share = get_package_share_directory('scara_dynamics')
    params_file = LaunchConfiguration('params_file')
    namespace = LaunchConfiguration('namespace')
    overrides = {'mode': LaunchConfiguration('mode'),
                 'profile': LaunchConfiguration('profile')}
    separate = [Node(package=package, executable=executable, output='screen',
                     parameters=[params_file, overrides])
                for package, executable, _ in NODES]
    container = Node(package='scara_dynamics', executable='scara_container', output='screen',
                     arguments=['--nodes', ','.join(name for _, _, name in NODES)],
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
