from setuptools import find_packages, setup

package_name = 'scara_runtime'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['fastdds_profile.xml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='SCARA suite developers',
    maintainer_email='scara-suite@example.org',
    description='How the SCARA suite runs on ROS 2: executor, schedules, time, start-up, '
                'parameters, in-process delivery, and bags.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'bag_recorder = scara_runtime.bag.recorder:main',
            'bag_player = scara_runtime.bag.player:main',
        ],
    },
)
