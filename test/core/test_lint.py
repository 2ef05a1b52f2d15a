"""flake8 with 99-column lines (ament_lint's setting) over the project's Python."""
import subprocess
import sys

from conftest import ROOT


def test_flake8_clean():
    result = subprocess.run([sys.executable, '-m', 'flake8', 'ros2_ws/src', 'scripts', 'test'],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
