"""Every import of a package's modules is declared in its package.xml (so rosdep and a
full install bring what the code needs)."""
import ast
import re
import sys

import pytest
from conftest import ROOT

SRC = ROOT / 'ros2_ws' / 'src'
#: Python modules and the rosdep keys that provide them.
KEYS = {'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
        'pinocchio': 'pinocchio', 'mcap': 'python3-mcap', 'meshcat': 'python3-meshcat',
        'foxglove': 'python3-foxglove-sdk', 'zstandard': 'python3-zstandard',
        'lz4': 'python3-lz4', 'zmq': 'python3-zmq', 'pytest': 'python3-pytest',
        'matplotlib': 'python3-matplotlib', 'websockets': 'python3-websockets',
        'sympy': 'python3-sympy'}


def imported_top_levels(package: str) -> set[str]:
    names = set()
    paths = list((SRC / package / package).rglob('*.py')) + list((SRC / package).glob(
        'launch/*.py'))
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {alias.name.split('.')[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split('.')[0])
    return names - set(sys.stdlib_module_names) - {package, '__future__'}


@pytest.mark.parametrize('package', ['scara_runtime', 'scara_description', 'scara_kinematics',
                                     'scara_dynamics', 'scara_control', 'scara_viz',
                                     'scara_bringup', 'scara_testing'])
def test_every_import_is_declared(package):
    declared = set(re.findall(r'<(?:exec_)?depend>([\w-]+)</', (SRC / package / 'package.xml')
                              .read_text()))
    missing = sorted(name for name in imported_top_levels(package)
                     if KEYS.get(name, name) not in declared)
    assert not missing, f'{package}/package.xml does not declare {missing}'
