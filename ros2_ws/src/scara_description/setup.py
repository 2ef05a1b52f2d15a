import glob

from setuptools import find_packages, setup

package_name = 'scara_description'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', ['config/scara.yaml']),
        ('share/' + package_name + '/config/arms', sorted(glob.glob('config/arms/*.yaml'))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='SCARA suite developers',
    maintainer_email='scara-suite@example.org',
    description=('The SCARA as data: one frozen robot description (DH chain, links, limits, SI '
                 'units) loaded and checked once, the URDF and kinematic tree made from it, and '
                 'state_publisher (robot_description, /tf, /tf_static).'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'state_publisher = scara_description.nodes.state_publisher:main',
        ],
    },
)
