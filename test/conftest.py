"""Shared test set-up: paths of the repository, and the real ROS 2 node fixtures."""
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'scara.yaml'

pytest_plugins = ['ros_support']
