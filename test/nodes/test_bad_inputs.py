"""One line for a bad input, as a user meets it: every executable and script, run as a
process, answers a missing, unreadable or malformed parameter file, a value of the wrong
type and a bad argument with one line on stderr (the file, the line where rcl gives one,
the parameter, the reason), exit code 2 and no traceback. Layered parameter files, and
scripts that stay quiet on good input."""
import subprocess
import sys

import pytest
import yaml
from conftest import CONFIG, INSTALL, ROOT

pytestmark = pytest.mark.ros

EXECUTABLES = [('scara_kinematics', 'kinematics_server'),
               ('scara_kinematics', 'jacobian_publisher'),
               ('scara_dynamics', 'dynamics_server'),
               ('scara_dynamics', 'joint_state_simulator'),
               ('scara_control', 'reference_generator'),
               ('scara_control', 'computed_torque_controller'),
               ('scara_description', 'state_publisher'),
               ('scara_viz', 'viewer'),
               ('scara_bringup', 'scara_container'),
               ('scara_runtime', 'bag_recorder')]
#: A parameter of each node set to a string where it takes a number (or a number for a
#: string), and the words of its answer.
WRONG_TYPE = {'kinematics_server': ('ik.reach_tolerance: "far"', 'ik.reach_tolerance'),
              'jacobian_publisher': ('singularity_threshold: "low"', 'singularity_threshold'),
              'dynamics_server': ('backend: 3', 'backend'),
              'joint_state_simulator': ('rate_hz: "fast"', 'rate_hz'),
              'reference_generator': ('sine.frequency: "slow"', 'sine.frequency'),
              'computed_torque_controller': ('gains.kp: "stiff"', "gains.kp = 'stiff'"),
              'state_publisher': ('publish_frequency: "often"', 'publish_frequency'),
              'viewer': ('port: "web"', 'port'),
              'scara_container': ('rate_hz: "fast"', 'rate_hz')}


def params(tmp_path, name: str, body: str):
    path = tmp_path / name
    path.write_text(body)
    return path


@pytest.fixture(scope='module')
def files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('bad-params')
    return {
        # rcl reads the YAML but refuses it: line 2 holds a sequence where a key belongs
        'semantic': (params(tmp, 'semantic.yaml', 'robot:\n  dh: [1,2\n'), 'semantic.yaml:2: '
                     'Sequences can only be values and not keys in params'),
        # not YAML at all: the flow sequence never ends (rcl: near line 4)
        'syntax': (params(tmp, 'syntax.yaml', '/**:\n  ros__parameters:\n    robot:\n'
                          '      dh: [1,2\n'), "syntax.yaml:4: not valid YAML (expected ',' or"),
        'missing': (tmp / 'absent.yaml', 'absent.yaml: no such file'),
        'directory': (tmp, 'cannot read (is a directory)'),
    }


def run(command, timeout=60.0) -> subprocess.CompletedProcess:
    return subprocess.run([str(c) for c in command], capture_output=True, text=True,
                          timeout=timeout)


def one_line(result: subprocess.CompletedProcess) -> str:
    """The one line a refused input gets: exit 2, one line on stderr, no traceback."""
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    assert len(lines) == 1 and 'Traceback' not in result.stderr, result.stderr
    return lines[0]


def command(package: str, name: str, *ros: str) -> list:
    exe = INSTALL / package / 'lib' / package / name
    head = [exe, '/tmp/never-a-bag'] if name == 'bag_recorder' else [exe]
    return [*head, '--ros-args', '--params-file', CONFIG, *ros]


@pytest.mark.parametrize('package, name', EXECUTABLES)
@pytest.mark.parametrize('case', ['semantic', 'syntax', 'missing', 'directory'])
def test_a_bad_parameter_file_is_one_line(files, package, name, case):
    path, words = files[case]
    line = one_line(run(command(package, name, '--params-file', path)))
    assert line.startswith(f'[ERROR] {name}: ') and words in line, line


@pytest.mark.parametrize('package, name', [e for e in EXECUTABLES if e[1] in WRONG_TYPE])
def test_a_value_of_the_wrong_type_names_its_file_line_and_parameter(tmp_path, package, name):
    setting, words = WRONG_TYPE[name]
    path = params(tmp_path, 'mine.yaml', f'# mine\n/**:\n  ros__parameters:\n    {setting}\n')
    line = one_line(run(command(package, name, '--params-file', path)))
    assert f'{path}:4: ' in line and words in line, line


def test_a_bad_robot_value_names_its_file_and_line(tmp_path):
    path = params(tmp_path, 'arm.yaml', '/**:\n  ros__parameters:\n    robot:\n      dh:\n'
                  '        a: [0.0, 0.4]\n')
    line = one_line(run(command('scara_control', 'computed_torque_controller',
                                '--params-file', path)))
    assert f'{path}:5: robot.dh.a = [0.0, 0.4]: expected 4 values, got 2' in line, line


@pytest.mark.parametrize('package, name', [EXECUTABLES[0], EXECUTABLES[8], EXECUTABLES[9]])
def test_a_bad_ros_argument_is_one_line(package, name):
    line = one_line(run(command(package, name, '-p', 'no-value')))
    assert 'bad ROS arguments' in line and "'-p no-value'" in line, line


LAUNCH = ROOT / 'scripts' / 'launch.sh'


def print_params(*args) -> dict:
    result = run([LAUNCH, *args, '--print-params'])
    assert result.returncode == 0 and not result.stderr, result.stderr
    return yaml.safe_load(result.stdout)


def test_launch_layers_parameter_files_on_the_default(tmp_path):
    # a file that holds only the value it changes, and a later one that changes it again
    mine = params(tmp_path, 'mine.yaml', '/**:\n  ros__parameters:\n    robot.dh.a: '
                  '[0.0, 0.45, 0.25, 0.0]\n    gains:\n      kp: [100.0, 100.0, 100.0, 100.0]\n')
    later = params(tmp_path, 'later.yaml', '/**:\n  ros__parameters:\n    robot:\n      dh:\n'
                   '        a: [0.0, 0.5, 0.25, 0.0]\n')
    default = yaml.safe_load(CONFIG.read_text())['/**']['ros__parameters']['robot']
    merged = print_params('--params-file', mine)
    nodes = ('reference_generator', 'joint_state_simulator', 'computed_torque_controller',
             'jacobian_publisher', 'state_publisher', 'kinematics_server', 'dynamics_server')
    assert set(merged) == {f'/scara/{n}' for n in nodes}
    for node in merged.values():
        robot = node['ros__parameters']['robot']
        assert robot['dh']['a'] == [0.0, 0.45, 0.25, 0.0]
        assert robot['dh']['d'] == default['dh']['d']  # the rest from config/scara.yaml
        assert robot['joint_names'] == default['joint_names']
    controller = merged['/scara/computed_torque_controller']['ros__parameters']
    assert controller['gains']['kp'] == [100.0] * 4 and controller['gains']['kd'] == [40.0] * 4
    merged = print_params('--params-file', mine, '--params-file', later)
    assert merged['/scara/kinematics_server']['ros__parameters']['robot']['dh']['a'] == [
        0.0, 0.5, 0.25, 0.0]  # later files win


def test_launch_without_the_default_says_what_is_missing(tmp_path):
    mine = params(tmp_path, 'mine.yaml', '/**:\n  ros__parameters:\n    robot.dh.a: '
                  '[0.0, 0.45, 0.25, 0.0]\n')
    line = one_line(run([LAUNCH, '--no-default-params', '--params-file', mine,
                         '--print-params']))
    assert 'robot.joint_names: missing: no parameter file given describes the robot' in line


def test_launch_with_a_malformed_file_starts_nothing_and_says_why_in_one_line(files):
    path, words = files['syntax']
    result = run([LAUNCH, '--params-file', path, '--duration', '20'], timeout=90)
    line = one_line(result)
    assert line.startswith('[ERROR] scara_container: ') and words in line, line


@pytest.mark.parametrize('script, args, words', [
    ('launch.sh', ['--params-file', '/absent.yaml'], '--params-file /absent.yaml: no such file'),
    ('launch.sh', ['--frobnicate'], 'unrecognized arguments: --frobnicate'),
    ('verify.sh', ['/tmp/never-a-report', '--params-file', '/absent.yaml'], 'no such file'),
    ('verify.sh', [], 'the following arguments are required: OUTDIR'),
    ('call.sh', ['fk', '0', '0', 'nan', '0'], 'every value must be a finite number'),
    ('call.sh', ['--arm', 'epson', 'fk', '0', '0', '0', '0'],
     "--arm 'epson': no such arm preset (config/arms has cobra600, "),
    ('launch.sh', ['--arm', 'epson'], "--arm 'epson': no such arm preset"),
    ('call.sh', ['--timeout', '-1', 'fk', '0', '0', '0', '0'], 'expected a positive number'),
    # the default arm's joints are joint1 .. joint4 (config/scara.yaml, DESIGN §1)
    ('call.sh', ['fk', '1', '2'],
     'fk: expected 4 joint positions (joint1 joint2 joint3 joint4), got 2'),
    ('call.sh', ['jacobian', '1', '2', 'x', '4'], "jacobian: 'x' is not a number"),
    ('call.sh', ['ik', '0.5', '-0.3'], 'ik: expected 4 target values (x y z in m, gamma in rad)'),
    ('call.sh', ['trajectory', '--point', '1', '0', '0', '0'],
     'trajectory --point: expected T (s) and 4 joint positions (joint1 joint2 joint3 joint4), '
     'got 4'),
    ('call.sh', ['player', 'rate'], 'player rate: expected a value'),
    ('call.sh', ['player', 'pause', '1'], 'player pause: takes no value'),
    ('call.sh', ['player', 'seek', 'inf'], 'expected a finite number'),
    ('call.sh', ['player', 'rewind'], "invalid choice: 'rewind'"),
    ('record.sh', [], 'expected DIR [TOPIC ...], -o DIR [TOPIC ...] or --recover DIR'),
    ('record.sh', ['/tmp/never-a-bag', '--max-bag-duration', 'soon'],
     "argument --max-bag-duration: invalid float value: 'soon'"),
    ('call.sh', ['recorder', 'rewind'], "invalid choice: 'rewind'"),
    # what follows view.sh is ROS arguments: a plain option is one line, not rclpy's traceback
    ('view.sh', ['--frobnicate'], 'unknown ROS argument --frobnicate: after --ros-args'),
    ('status.sh', ['--period', '0'], '--period 0: expected seconds in [0.05, 60]'),
    ('soak.sh', ['0'], 'expected a positive number of seconds'),
    ('bench.sh', ['teleport'], "invalid choice: 'teleport'"),
    ('generate_urdf.py', ['--params-file', ROOT / 'test' / 'conftest.py', '--check'],
     'conftest.py: line'),
])
def test_every_script_answers_a_bad_argument_in_one_line(script, args, words):
    head = [sys.executable] if script.endswith('.py') else []
    line = one_line(run([*head, ROOT / 'scripts' / script, *args]))
    assert words in line, line


def test_scripts_are_quiet_on_good_input(tmp_path):
    bag = tmp_path / 'bag'
    # 2 s of simulated time (2 s of the wall clock were once over before a loaded
    # machine's container had published anything: a bag of no suite topic)
    result = run([LAUNCH, '--sim-time', '--duration', '2', '--record', bag], timeout=90)
    assert result.returncode == 0 and not result.stderr, result.stderr
    # 2 s of tracking and the default 3 s transient: the RMS is undefined, said in words
    result = run([sys.executable, ROOT / 'scripts' / 'plot_bag.py', bag, tmp_path / 'plots'])
    assert result.returncode == 0 and not result.stderr, result.stderr
    assert 'tracking RMS: undefined: no tracking sample after the 3 s transient' in (
        result.stdout)
    result = run([sys.executable, ROOT / 'scripts' / 'generate_urdf.py', '--check'])
    assert result.returncode == 0 and not result.stderr and not result.stdout, result.stderr
