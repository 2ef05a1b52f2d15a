"""`colcon test` runs the suite: scara_testing's pytest configuration points colcon's pytest
at test/ (one cheap test selected here, so the suite does not run itself). Among the node
tests, not the ROS-free ones of --quick: it runs colcon, and colcon's pytest collects the
whole suite."""
import shutil
import subprocess
import xml.etree.ElementTree as ElementTree

import pytest
from conftest import ROOT

pytestmark = pytest.mark.ros


def _colcon_test(tmp_path) -> subprocess.CompletedProcess:
    return subprocess.run(
        ['colcon', '--log-base', str(tmp_path / 'log'), 'test', '--packages-select',
         'scara_testing', '--test-result-base', str(tmp_path / 'results'),
         '--pytest-args', '-p', 'no:cacheprovider', '-k',
         'test_a_schema_that_names_a_parameter_twice_is_refused'],
        cwd=ROOT / 'ros2_ws', capture_output=True, text=True, timeout=300)


def test_colcon_test_runs_the_suites_tests(tmp_path):
    # hypothesis keeps its examples in the cwd, the package's source folder: not left there
    left = ROOT / 'ros2_ws' / 'src' / 'scara_testing' / '.hypothesis'
    existed = left.exists()
    try:
        result = _colcon_test(tmp_path)
    finally:
        if not existed:
            shutil.rmtree(left, ignore_errors=True)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    report = ElementTree.parse(tmp_path / 'results' / 'scara_testing' / 'pytest.xml')
    suite = report.getroot().find('testsuite')
    # the one test selected, found under the repository's test/ and passed
    assert (int(suite.get('tests')), int(suite.get('failures')), int(suite.get('errors'))) \
        == (1, 0, 0)
    case = suite.find('testcase')
    assert case.get('classname').endswith('test_parameter_schemas'), case.attrib
