"""status.sh's screen (scripts/status.py; no ROS): one arm's statuses worst first; a cell's
(several hardware ids) arm by arm, each line saying whose, two arms' statuses of one name
both shown."""
import importlib.util
import types

from conftest import ROOT

_SPEC = importlib.util.spec_from_file_location('status_script', ROOT / 'scripts' / 'status.py')
STATUS = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(STATUS)  # a script, not a package: loaded from its file


def status(hardware, name, level, message):
    """A diagnostic_msgs/DiagnosticStatus's fields as status.py reads them (level: bytes)."""
    return types.SimpleNamespace(level=bytes([level]), name=name, message=message,
                                 hardware_id=hardware)


def test_one_arm_is_worst_first_and_a_cell_is_grouped_by_arm():
    now = 100.0
    one = {('/scara', 'controller: loop'): (99.5, status('/scara', 'controller: loop', 0, 'ok')),
           ('/scara', 'simulator: loop'): (99.5, status('/scara', 'simulator: loop', 1, 'late'))}
    text, worst = STATUS.screen(one, now, 1.0)
    rows = text.splitlines()[1:]
    assert worst == 1 and rows[0].startswith('WARN') and 'simulator: loop' in rows[0]
    assert '[' not in text  # one arm: nobody's name in the lines
    cell = {(h, 'controller: loop'): (99.5, status(h, 'controller: loop', level, m))
            for h, level, m in (('/seed', 0, 'tracking'), ('/cobra', 2, 'safe output'))}
    cell[('/seed', 'simulator: loop')] = (90.0, status('/seed', 'simulator: loop', 0, 'ok'))
    text, worst = STATUS.screen(cell, now, 1.0)
    lines = text.splitlines()
    assert worst == 3 and 'from 2 arms' in lines[0]  # the old report is STALE
    # the arm with the worst status first (/seed's stale one), then the other
    assert [line.split()[1] for line in lines[1:]] == ['[/seed]', '[/seed]', '[/cobra]']
    assert lines[1].startswith('STALE') and lines[3].startswith('ERROR')
    assert sum('controller: loop' in line for line in lines) == 2
