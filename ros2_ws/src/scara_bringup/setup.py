from setuptools import find_packages, setup

package_name = 'scara_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', ['launch/scara.launch.py']),
        ('share/' + package_name + '/config/cells', ['config/cells/two_arms.yaml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='SCARA suite developers',
    maintainer_email='scara-suite@example.org',
    description=('Bringing the SCARA suite up: the table of its nodes, scara_container (several '
                 'nodes in one process), and launch/scara.launch.py for full installs.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'scara_container = scara_bringup.container:main',
        ],
    },
)
