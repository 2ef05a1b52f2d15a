from setuptools import find_packages, setup

package_name = 'scara_kinematics'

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
    description=('SCARA kinematics: exact FK, all-solution IK, geometric Jacobians and setpoints'
                 ' in time, served over ROS 2 (kinematics_server, jacobian_publisher).'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'kinematics_server = scara_kinematics.nodes.kinematics_server:main',
            'jacobian_publisher = scara_kinematics.nodes.jacobian_publisher:main',
        ],
    },
)
