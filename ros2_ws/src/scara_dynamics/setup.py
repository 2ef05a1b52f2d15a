from setuptools import find_packages, setup

package_name = 'scara_dynamics'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', ['launch/scara.launch.py']),
        ('share/' + package_name + '/config', ['../../../config/scara.yaml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='SCARA suite developers',
    maintainer_email='scara-suite@example.org',
    description='PRRP SCARA dynamics, simulator and computed-torque control over ROS 2.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'dynamics_server = scara_dynamics.nodes.dynamics_server:main',
            'joint_state_simulator = scara_dynamics.nodes.joint_state_simulator:main',
            'reference_generator = scara_dynamics.nodes.reference_generator:main',
            'computed_torque_controller = scara_dynamics.nodes.computed_torque_controller:main',
            'state_publisher = scara_dynamics.nodes.state_publisher:main',
            'viewer = scara_dynamics.nodes.viewer:main',
            'foxglove_bridge = scara_dynamics.nodes.foxglove_bridge:main',
            'scara_container = scara_dynamics.nodes.container:main',
        ],
    },
)
