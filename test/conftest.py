"""Shared test set-up: paths of the repository, and the real ROS 2 node fixtures."""
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'scara.yaml'
#: The workspace's install space (scripts/setup.sh builds it).
INSTALL = ROOT / 'ros2_ws' / 'install'

pytest_plugins = ['scara_testing.ros']
