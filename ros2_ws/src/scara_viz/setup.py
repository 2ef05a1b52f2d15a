from setuptools import find_packages, setup

package_name = 'scara_viz'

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
    description=('Seeing the SCARA: the Meshcat viewer (viewer) and the Foxglove WebSocket '
                 'bridge (foxglove_bridge).'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'viewer = scara_viz.nodes.viewer:main',
            'foxglove_bridge = scara_viz.nodes.foxglove_bridge:main',
        ],
    },
)
