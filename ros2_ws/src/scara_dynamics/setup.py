from setuptools import find_packages, setup

package_name = 'scara_dynamics'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='SCARA suite developers',
    maintainer_email='scara-suite@example.org',
    description=('SCARA dynamics: the closed-form Euler-Lagrange model and its Pinocchio twin, '
                 'base parameters and identification, and the torque-driven simulator '
                 '(dynamics_server, joint_state_simulator).'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'dynamics_server = scara_dynamics.nodes.dynamics_server:main',
            'joint_state_simulator = scara_dynamics.nodes.joint_state_simulator:main',
        ],
    },
)
