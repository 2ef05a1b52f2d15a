"""bag_player (scripts/play.sh) over DDS: the bytes as recorded, in log-time order, at the
rate asked; latched topics offered latched and their last message before a start
offset published first; topic filters; /clock from the bag's time; and the bags it
refuses, each with one line and exit 2. The bags are written here by the suite's
writer (bag.mcap_writer) and by rosbags' own, with bytes from runtime.cdr (rmw's
exact CDR, test_cdr.py)."""
import os
import sqlite3
import subprocess
import time

import pytest
from conftest import ROOT
from rclpy.qos import DurabilityPolicy
from rosgraph_msgs.msg import Clock
from scara_runtime.bag.mcap_writer import BagWriter, message_definition, share_msg_reader
from scara_runtime.cdr import encoder
from sensor_msgs.msg import JointState
from std_msgs.msg import String

pytestmark = pytest.mark.ros
PLAY = ROOT / 'scripts' / 'play.sh'
MS = 1_000_000
T0 = 1_700_000_000 * 10**9  # the bag's first log time
COUNT = 2000  # joint states, 1 ms apart: a 2 s bag
STREAM = [{'history': 'keep_last', 'depth': 100, 'reliability': 'reliable',
           'durability': 'volatile'}]
#: 11 characters: 4 + 4 + 12 bytes of CDR, no trailing padding (rmw pads to 4: with
#: padding to add, runtime.cdr's bytes would not be rmw's own)
DESCRIPTION = '<robot/>   '
LATCHED = [{'history': 'keep_last', 'depth': 1, 'reliability': 'reliable',
            'durability': 'transient_local'}]


def joint_state_bytes(k: int) -> bytes:
    msg = JointState(name=['joint1'], position=[0.001 * k])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(T0 + k * MS, 10**9)
    return encoder(JointState)(msg)


@pytest.fixture(scope='module')
def suite_bag(tmp_path_factory):
    """robot_description (latched) once at T0, then COUNT joint states 1 ms apart."""
    path = tmp_path_factory.mktemp('player') / 'bag'
    read = share_msg_reader(os.environ['AMENT_PREFIX_PATH'].split(':'))
    bag = BagWriter(path)
    for topic, type_name, offered in (('/play/robot_description', 'std_msgs/msg/String',
                                       LATCHED),
                                      ('/play/joint_states', 'sensor_msgs/msg/JointState',
                                       STREAM)):
        bag.add_topic(topic, type_name, message_definition(type_name, read), offered, '')
    bag.write('/play/robot_description', encoder(String)(String(data=DESCRIPTION)), T0)
    for k in range(COUNT):
        bag.write('/play/joint_states', joint_state_bytes(k), T0 + k * MS)
    bag.close()
    return path


def play(bag, prefix, *args):
    """The player on ``bag`` with its topics remapped under ``prefix`` (each test its own
    topics: the player waits for the first subscriber of each, and another test's capture
    would be that subscriber)."""
    remaps = [f'/play/{name}:={prefix}/{name}' for name in ('joint_states',
                                                            'robot_description')]
    # 10 s for the capture's discovery: a participant of this busy test process can take
    # one announcement period of Fast DDS (3 s) to be found; the player waits 2 s by default
    return subprocess.Popen([str(PLAY), str(bag), '--wait-for-subscribers', '10',
                             *map(str, args), '--remap', *remaps],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def finish(process, timeout=60):
    out, _ = process.communicate(timeout=timeout)
    assert process.returncode == 0, out
    return out


def test_every_message_is_played_as_recorded_in_order_and_at_the_rate(suite_bag, capture):
    rx = capture({'/p1/joint_states': JointState, '/p1/robot_description': String}, 'play1')
    started = time.monotonic()
    out = finish(play(suite_bag, '/p1', '--rate', '4'))
    elapsed = time.monotonic() - started
    rx.wait_for('/p1/joint_states', COUNT)
    received = [data for _, data in rx.raw['/p1/joint_states']]
    assert received == [joint_state_bytes(k) for k in range(COUNT)]  # byte for byte
    assert [d for _, d in rx.raw['/p1/robot_description']] == [
        encoder(String)(String(data=DESCRIPTION))]
    # 2 s of bag at rate 4: 0.5 s of playing, after the start-up (seconds here)
    times = [t for t, _ in rx.raw['/p1/joint_states']]
    played = (times[-1] - times[0]) * 1e-9
    assert 0.45 <= played <= 0.5 + 1.5, (played, elapsed)
    assert f'played {COUNT + 1} messages' in out


def test_a_start_offset_publishes_the_latched_topics_last_message_first(suite_bag, capture):
    rx = capture({'/p2/joint_states': JointState, '/p2/robot_description': String}, 'play2')
    finish(play(suite_bag, '/p2', '--start-offset', '1.5', '--rate', '4'))
    rx.wait_for('/p2/joint_states', 500)
    # robot_description was logged at T0, before the offset: published all the same
    assert len(rx.raw['/p2/robot_description']) == 1
    first = rx.messages('/p2/joint_states')[0][1]
    assert first.header.stamp.sec * 10**9 + first.header.stamp.nanosec == T0 + 1500 * MS
    assert rx.count('/p2/joint_states') == COUNT - 1500


def test_latched_topics_are_offered_latched(suite_bag, capture):
    rx = capture({'/p3/robot_description': String}, 'play3')
    process = play(suite_bag, '/p3', '--delay', '2', '--topics', '/play/robot_description')
    deadline = time.monotonic() + 20
    while not rx.node.get_publishers_info_by_topic('/p3/robot_description'):
        assert time.monotonic() < deadline
        time.sleep(0.05)
    [info] = rx.node.get_publishers_info_by_topic('/p3/robot_description')
    assert info.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
    out = finish(process)
    assert 'played 1 messages' in out, out  # --topics: only that one


def test_clock_follows_the_bags_time_at_40_hz(suite_bag, capture):
    rx = capture({'/clock': Clock}, 'play4')
    finish(play(suite_bag, '/p4', '--clock', '--exclude-topics', '/play/robot_description'))
    clocks = [m.clock.sec * 10**9 + m.clock.nanosec for _, m in rx.messages('/clock')]
    # 2 s of bag at rate 1 and 40 Hz: ~80 clocks, each inside the bag's time, rising
    assert 60 <= len(clocks) <= 100, len(clocks)
    assert T0 <= clocks[0] < T0 + 100 * MS and clocks[-1] <= T0 + COUNT * MS
    assert clocks == sorted(clocks)


def test_a_bag_written_by_rosbags_plays_too(tmp_path, capture):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    path = tmp_path / 'rosbags-bag'
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection('/play/joint_states', 'sensor_msgs/msg/JointState',
                                           typestore=store)
        for k in range(100):
            writer.write(connection, T0 + k * MS, joint_state_bytes(k))
    rx = capture({'/p5/joint_states': JointState}, 'play5')
    finish(play(path, '/p5'))
    rx.wait_for('/p5/joint_states', 100)
    expected = [joint_state_bytes(k) for k in range(100)]
    assert [d for _, d in rx.raw['/p5/joint_states']] == expected


def _one_line(args, words):
    result = subprocess.run([str(PLAY), *map(str, args)], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = [x for x in result.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and words in lines[0], result.stderr


def test_what_cannot_be_played_gets_one_line(suite_bag, tmp_path):
    _one_line([tmp_path / 'nowhere'], 'no such bag')
    (tmp_path / 'notes.txt').write_text('not a bag')
    _one_line([tmp_path / 'notes.txt'], 'not a bag')
    _one_line([suite_bag, '--topics', '/play/nothing'], '/play/nothing: not in')
    _one_line([suite_bag, '--rate', '-1'], '--rate -1: expected a positive number')
    _one_line([suite_bag, '--regex', '(('], "regex '(('")
    db3 = tmp_path / 'old'
    db3.mkdir()
    sqlite3.connect(db3 / 'old_0.db3').close()
    _one_line([db3], 'rosbags-convert')
    # a bag whose recorder was killed: no summary
    cut = tmp_path / 'cut'
    cut.mkdir()
    whole = next(suite_bag.glob('*.mcap')).read_bytes()
    (cut / 'cut_0.mcap').write_bytes(whole[:len(whole) // 2])
    _one_line([cut], 'record.sh --recover')


def test_a_split_bag_and_a_bare_mcap_play_too(suite_bag, tmp_path, capture):
    """Two files in metadata.yaml (as rosbag2 splits a bag), played as one in log-time
    order; and one .mcap file alone (its channels carry the offered QoS)."""
    import yaml

    read = share_msg_reader(os.environ['AMENT_PREFIX_PATH'].split(':'))
    split = tmp_path / 'split'
    parts = []
    for index, ks in enumerate((range(0, 50), range(50, 100))):
        bag = BagWriter(split, file_name=f'split_{index}.mcap')
        bag.add_topic('/play/joint_states', 'sensor_msgs/msg/JointState',
                      message_definition('sensor_msgs/msg/JointState', read), STREAM, '')
        for k in ks:
            bag.write('/play/joint_states', joint_state_bytes(k), T0 + k * MS)
        parts.append(bag.close())
    info = parts[0]['rosbag2_bagfile_information']
    info['relative_file_paths'] = ['split_0.mcap', 'split_1.mcap']
    info['message_count'] = 100
    (split / 'metadata.yaml').write_text(yaml.safe_dump(parts[0]))
    expected = [joint_state_bytes(k) for k in range(100)]
    rx = capture({'/p6/joint_states': JointState}, 'play6')
    finish(play(split, '/p6'))
    rx.wait_for('/p6/joint_states', 100)
    assert [d for _, d in rx.raw['/p6/joint_states']] == expected
    rx = capture({'/p7/joint_states': JointState}, 'play7')
    finish(play(split / 'split_1.mcap', '/p7'))  # the second half alone
    rx.wait_for('/p7/joint_states', 50)
    assert [d for _, d in rx.raw['/p7/joint_states']] == expected[50:]


def test_loop_plays_the_window_again_until_stopped(suite_bag, capture):
    import signal

    rx = capture({'/p8/joint_states': JointState}, 'play8')
    process = play(suite_bag, '/p8', '--loop', '--playback-duration', '0.1', '--rate', '2')
    # 0.1 s of bag: stamps 0 to 100 ms (101 states) each round, 50 ms of wall at rate 2
    rx.wait_for('/p8/joint_states', 3 * 101, timeout=30)
    process.send_signal(signal.SIGINT)
    assert process.wait(30) == 0
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec - T0
              for _, m in rx.messages('/p8/joint_states')]
    assert stamps[:202] == [k * MS for k in range(101)] * 2


def test_keyboard_controls_on_a_terminal_and_the_terminal_restored(suite_bag, capture):
    """Standard input a terminal (a pty): --start-paused holds every message until space;
    space again pauses (nothing comes for 0.5 s), the right arrow plays exactly one
    message, up raises the rate by 10 %; space finishes the bag. The terminal's modes are
    as they were once the player exits."""
    import pty
    import termios

    controller, terminal = pty.openpty()
    before = termios.tcgetattr(terminal)
    rx = capture({'/p9/joint_states': JointState}, 'play9')
    process = subprocess.Popen([str(PLAY), str(suite_bag), '--start-paused',
                                '--topics', '/play/joint_states', '--wait-for-subscribers',
                                '10', '--remap', '/play/joint_states:=/p9/joint_states'],
                               stdin=terminal, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)

    def key(data: bytes, settle: float = 0.5) -> int:
        os.write(controller, data)
        time.sleep(settle)
        return rx.count('/p9/joint_states')

    try:
        time.sleep(4.0)  # start-up and discovery: paused, nothing is played
        assert rx.count('/p9/joint_states') == 0
        os.write(controller, b' ')  # playing (on a slow machine the player may still be
        rx.wait_for('/p9/joint_states', 1, timeout=20)  # starting: then it starts playing)
        held = key(b' ')  # paused again
        assert key(b'', 0.5) == held
        assert key(b'\x1b[C') == held + 1  # the next message, and only it
        key(b'\x1b[A', 0.2)  # rate 1.1
        key(b' ', 0.0)  # and on to the end
        out, _ = process.communicate(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0, out
    assert 'rate 1.1' in out and out.count('paused at') == 1, out
    assert rx.count('/p9/joint_states') == COUNT
    assert termios.tcgetattr(terminal) == before  # cbreak undone
    os.close(terminal)
    os.close(controller)


def test_the_services_pause_step_set_the_rate_and_seek_as_rosbag2s(suite_bag, ros_client,
                                                                   capture):
    """rosbag2's control services, by their names, on rosbag2_interfaces' types. The
    clients are made in an order where the probe each one sends first (service_client:
    the type's default request, maybe more than once) leaves nothing to guess: pause
    while paused, a seek to time 0 (the start) at the start, a play_next counted from,
    resume last (idempotent), toggle judged against is_paused read around it."""
    import math

    from builtin_interfaces.msg import Time
    from scara_testing.ros import service_client
    from rosbag2_interfaces.srv import (GetRate, IsPaused, Pause, PlayNext, Resume, Seek,
                                        SetRate, TogglePaused)
    from scara_runtime.services import call

    node, executor = ros_client
    rx = capture({'/p10/joint_states': JointState, '/p10/robot_description': String},
                 'play10')
    process = play(suite_bag, '/p10', '--start-paused', '--rate', '2',
                   '--ros-args', '-r', '__node:=player10', '--')

    def client(srv_type, name):  # the player's services are under play.sh's /scara
        if name not in clients:
            clients[name] = service_client(ros_client, srv_type, f'/scara/player10/{name}')
        return clients[name]

    def ask(srv_type, name, **fields):
        return call(executor, client(srv_type, name), srv_type.Request(**fields))

    def stamps(start):
        return [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec - T0
                for _, m in rx.messages('/p10/joint_states', start)]

    def settled(topic):  # what was published has arrived (nothing more comes while paused)
        time.sleep(0.3)
        return rx.count(topic)

    clients = {}
    try:
        assert ask(IsPaused, 'is_paused').paused
        assert ask(GetRate, 'get_rate').rate == 2.0
        for bad in (0.0, -1.0, math.nan, math.inf):
            assert not ask(SetRate, 'set_rate', rate=bad).success, bad
        assert ask(GetRate, 'get_rate').rate == 2.0
        ask(Pause, 'pause')  # paused already: nothing changes
        assert ask(Seek, 'seek', time=Time()).success  # before the bag: to its start
        assert settled('/p10/joint_states') == 0
        assert ask(PlayNext, 'play_next').success  # the client's probe played some too
        played = settled('/p10/joint_states')
        assert played >= 1 and stamps(0) == [k * MS for k in range(played)]
        assert ask(PlayNext, 'play_next').success
        assert settled('/p10/joint_states') == played + 1
        assert stamps(played) == [played * MS]  # the next one, exactly one
        # a seek to 1.5 s: the latched robot_description (logged at T0) comes first
        described = rx.count('/p10/robot_description')
        sec, nanosec = divmod(T0 + 1500 * MS, 10**9)
        assert ask(Seek, 'seek', time=Time(sec=sec, nanosec=nanosec)).success
        assert settled('/p10/robot_description') == described + 1
        assert ask(PlayNext, 'play_next').success
        settled('/p10/joint_states')
        assert stamps(played + 1) == [1500 * MS]
        end_sec = (T0 + COUNT * MS) // 10**9 + 1  # after the last message
        assert not ask(Seek, 'seek', time=Time(sec=end_sec)).success  # refused, in place
        assert ask(PlayNext, 'play_next').success
        settled('/p10/joint_states')
        assert stamps(played + 2) == [1501 * MS]
        assert ask(SetRate, 'set_rate', rate=4.0).success
        assert ask(GetRate, 'get_rate').rate == 4.0
        # the same from the shell: call.sh player
        shell = [str(ROOT / 'scripts' / 'call.sh'), 'player', '--node', 'player10']
        asked = subprocess.run(shell + ['get-rate'], capture_output=True, text=True,
                               timeout=60)
        assert asked.returncode == 0 and asked.stdout.strip() == 'rate: 4.0', asked
        refused = subprocess.run(shell + ['rate', '0'], capture_output=True, text=True,
                                 timeout=60)
        assert refused.returncode == 1 and 'success: False' in refused.stdout, refused
        ask(Resume, 'resume')
        assert not ask(IsPaused, 'is_paused').paused
        assert not ask(PlayNext, 'play_next').success  # only while paused
        client(TogglePaused, 'toggle_paused')  # its probe toggled: read the state after it
        before = ask(IsPaused, 'is_paused').paused
        ask(TogglePaused, 'toggle_paused')
        assert ask(IsPaused, 'is_paused').paused != before
        ask(Resume, 'resume')
        out = finish(process)
    finally:
        if process.poll() is None:
            process.kill()
    # the rest of the bag, in order, after 1501 ms
    rest = stamps(played + 3)
    assert rest == sorted(rest) and rest[-1] == (COUNT - 1) * MS, rest[-5:]
    assert 'seek to' in out and 'refused' in out, out


def test_diagnostics_say_where_the_playback_is(suite_bag, capture):
    """'bag_player: playback' on /diagnostics (each 0.25 s): while playing, the count of
    messages played agrees with the bag time it reports (the latched description, then
    one joint state per bag millisecond: 1 + 1000 t, within 0.1 s of lateness); started
    paused, it says so at 0 s with nothing played."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    rx = capture({'/diagnostics': DiagnosticArray, '/p9/joint_states': JointState,
                  '/p9/robot_description': String}, 'play9', latched=['/p9/robot_description'])
    period = ('--ros-args', '-p', 'diagnostics.period:=0.25', '--')
    finish(play(suite_bag, '/p9', *period))

    def reports():
        return [(s, {v.key: v.value for v in s.values}) for _, a in rx.messages('/diagnostics')
                for s in a.status if s.name == 'bag_player: playback']
    playing = [(s, v) for s, v in reports() if v.get('state') == 'playing']
    assert len(playing) >= 4, [s.message for s, _ in reports()]  # a 2 s bag, 4 reports a s
    for status, values in playing:
        # never ahead of the bag time; behind it by no more than the lateness it reports
        # (on one core a stalled player said 2 played at 0.241 s, 240 ms late, WARN)
        at, late = float(values['bag time (s from its start)']), float(
            values['late at worst (ms)']) * 1e-3
        played = int(values['messages played'])
        assert 1 + 1000 * (at - late) - 100 <= played <= 1 + 1000 * at + 100, status.message
        assert status.level == (DiagnosticStatus.WARN if late > 0.010 else
                                DiagnosticStatus.OK), status.message
        assert values['rate'] == '1', status.message
    assert any(s.level == DiagnosticStatus.OK for s, _ in playing)
    assert float(playing[0][1]['bag time (s from its start)']) < 1.0
    paused = play(suite_bag, '/p9', '--start-paused', *period)
    try:
        deadline = time.monotonic() + 30
        while not [v for s, v in reports() if v.get('state') == 'paused']:
            assert time.monotonic() < deadline and paused.poll() is None, \
                [s.message for s, _ in reports()[-3:]]
            time.sleep(0.1)
    finally:
        paused.terminate()
        paused.communicate(timeout=30)
    status, values = next((s, v) for s, v in reports() if v.get('state') == 'paused')
    assert status.message == 'paused at 0.000 s of the bag' and values['messages played'] == '0'
