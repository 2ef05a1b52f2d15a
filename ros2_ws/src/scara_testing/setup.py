from setuptools import find_packages, setup

package_name = 'scara_testing'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    # colcon test runs pytest here, on the repository's test/ (setup.cfg's [tool:pytest])
    tests_require=['pytest'],
    zip_safe=True,
    maintainer='SCARA suite developers',
    maintainer_email='scara-suite@example.org',
    description=('What the tests and benchmarks of the SCARA suite share.'),
    license='Apache-2.0',
)
