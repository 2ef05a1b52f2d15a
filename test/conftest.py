"""Shared test set-up: paths of the repository, a ROS domain of the run's own, and the real
ROS 2 node fixtures (scara_testing.ros)."""
import os
import pathlib
import random

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'scara.yaml'
#: The workspace's install space (scripts/setup.sh builds it).
INSTALL = ROOT / 'ros2_ws' / 'install'

# scripts/test.sh gives each run a private domain on loopback (scara_private_domain); a run
# of pytest or colcon test without it gets one here, before any node starts, so that it
# never hears (nor drives) another run, or a robot on the default domain
if os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') != 'LOCALHOST' or \
        'ROS_DOMAIN_ID' not in os.environ:
    os.environ['ROS_DOMAIN_ID'] = str(101 + random.randrange(100))
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_LOCALHOST_ONLY', None)
# pytest-xdist's workers run test files side by side: each gets a domain of its own, so that
# their nodes (of the same names) never meet
if os.environ.get('PYTEST_XDIST_WORKER', '').startswith('gw'):
    worker = int(os.environ['PYTEST_XDIST_WORKER'][2:])
    os.environ['ROS_DOMAIN_ID'] = str(1 + (int(os.environ['ROS_DOMAIN_ID']) + 37 * (worker + 1))
                                      % 230)

pytest_plugins = ['scara_testing.ros']

#: The longest files (15 s or more each), run first: scripts/test.sh runs the files on
#: pytest-xdist workers (--dist loadfile hands them out in this order), so no worker is left
#: with a long file at the end while the others idle. Measured on 2 workers (--durations).
LONGEST_FIRST = ('test_launch.py', 'test_hosts.py', 'test_closed_loop.py',
                 'test_follow_joint_trajectory.py', 'test_other_arms.py', 'test_bag_player.py',
                 'test_cell_launch.py', 'test_bad_inputs.py', 'test_lifecycle.py',
                 'test_identification_loop.py', 'test_recorder.py', 'test_other_arm_scripts.py',
                 'test_lockstep_runs.py', 'test_generated_dynamics.py', 'test_replay.py',
                 'test_viewer.py', 'test_diagnostics.py', 'test_recorder_options.py',
                 'test_verify.py', 'test_soak.py', 'test_foxglove_bridge.py',
                 'test_cell_view.py')


def pytest_collection_modifyitems(session, config, items):
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # (stable: else as was)
