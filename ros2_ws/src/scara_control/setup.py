from setuptools import find_packages, setup

package_name = 'scara_control'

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
    description=('SCARA control: the computed-torque law and its supervisor, trajectories '
                 '(FollowJointTrajectory, JointTrajectory) and reference profiles '
                 '(computed_torque_controller, reference_generator).'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'computed_torque_controller = scara_control.nodes.computed_torque_controller:main',
            'reference_generator = scara_control.nodes.reference_generator:main',
        ],
    },
)
