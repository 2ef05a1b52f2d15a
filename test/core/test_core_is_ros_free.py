"""The rooms keep their promise: nothing under ``core/`` (nor the bag writer, reader and
playback schedule) imports rclpy,
and every executable's module lives under ``nodes/`` (or scara_runtime's ``bag/`` for the
recorder and the player).

The modules are discovered from the tree, so a new core module is checked without
being listed here.
"""
import ast
import subprocess
import sys

from conftest import ROOT

SRC = ROOT / 'ros2_ws' / 'src'
PACKAGES = ('scara_runtime', 'scara_description', 'scara_kinematics', 'scara_dynamics',
            'scara_control', 'scara_viz', 'scara_bringup')


def _module(path) -> str:
    package = path.relative_to(SRC).parts[0]  # ros2_ws/src/<package>/<package>/...
    return '.'.join(path.relative_to(SRC / package).with_suffix('').parts)


def ros_free_modules() -> list[str]:
    paths = []
    for package in PACKAGES:
        paths += sorted((SRC / package / package / 'core').glob('*.py'))
    # scara_runtime's ROS-free modules: the schedule arithmetic, parameter files, the bag
    # writer and its queue, reader (and its chunk reading) and playback schedule, the
    # process's scheduling, its stop signals
    paths += [SRC / 'scara_runtime/scara_runtime' / name for name in (
        'fixed_rate.py', 'parameter_files.py', 'sim_time.py', 'realtime.py', 'rate_stats.py',
        'stop_signals.py',
        'bag/mcap_writer.py',
        'bag/queued_writer.py', 'bag/reader.py', 'bag/chunks.py', 'bag/playback.py',
        'messages/checks.py', 'messages/joint_state.py', 'messages/stamps.py')]
    return [_module(p) for p in paths if p.name != '__init__.py']


def test_every_core_module_is_found():
    found = ros_free_modules()
    # one module of each room's known members, so a broken discovery cannot pass
    assert 'scara_description.core.description' in found
    assert 'scara_control.core.supervisor' in found
    assert 'scara_runtime.messages.joint_state' in found
    assert len(found) >= 20


def test_core_modules_do_not_import_rclpy():
    code = ('import sys\n'
            + ''.join(f'import {m}\n' for m in ros_free_modules())
            + 'print(sorted(m for m in sys.modules if m.split(".")[0] == "rclpy"))')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == '[]'


def test_every_entry_point_is_a_nodes_module_with_main():
    for package in PACKAGES:
        setup = ast.parse((SRC / package / 'setup.py').read_text())
        scripts = [node.value for node in ast.walk(setup)
                   if isinstance(node, ast.Constant) and isinstance(node.value, str)
                   and ' = ' in node.value]
        assert scripts, package
        for script in scripts:
            name, target = script.split(' = ')
            module, function = target.split(':')
            room = module.split('.')[1]
            assert room == 'nodes' or module in ('scara_runtime.bag.recorder',
                                                 'scara_runtime.bag.player',
                                                 'scara_bringup.container'), script
            path = SRC / package / (module.replace('.', '/') + '.py')
            assert f'def {function}(' in path.read_text(), script
