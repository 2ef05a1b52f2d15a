"""The suite's Fast DDS profile (runtime.middleware) over DDS: a node started the suite's
way wakes its writer's event thread about ten times less often per reliable sample than
Fast DDS's default does, and a user's own profile is left in charge.

Counted, not timed: the event thread's voluntary context switches (/proc) per
joint state received. With the default NACK suppression of 0 each sample sent to
a reliable reader arms an event that fires at once (2.5 wakes a message here);
with the suite's 10 ms one event serves every sample of 10 ms (0.25). A stall
of the machine only merges wakes, so it cannot make the suite's count higher."""
import pathlib

import pytest
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.ros
MESSAGES = 2000  # 2 s at 1 kHz

USER_PROFILE = '''<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="users_own" is_default_profile="true">
    <times><heartbeatPeriod><sec>3</sec><nanosec>0</nanosec></heartbeatPeriod></times>
  </data_writer>
</profiles>
'''


def event_thread_wakes(pid: int) -> int:
    """Voluntary context switches so far of the process's Fast DDS event thread."""
    for task in pathlib.Path(f'/proc/{pid}/task').iterdir():
        if (task / 'comm').read_text().startswith('dds.ev.'):
            for line in (task / 'status').read_text().splitlines():
                if line.startswith('voluntary_ctxt_switches:'):
                    return int(line.split()[1])
    raise AssertionError(f'no dds.ev thread in process {pid}')


@pytest.fixture(scope='module')
def simulators(start_node, capture, tmp_path_factory):
    user_xml = tmp_path_factory.mktemp('profile') / 'users_own.xml'
    user_xml.write_text(USER_PROFILE)
    suite = start_node('scara_dynamics', 'joint_state_simulator', namespace='/mw_suite')
    user = start_node('scara_dynamics', 'joint_state_simulator', namespace='/mw_user',
                      env={'FASTRTPS_DEFAULT_PROFILES_FILE': str(user_xml)})
    # a reliable reader of each (depth 1000), as the benchmarks' observer is
    rx = capture({'/mw_suite/joint_states': JointState, '/mw_user/joint_states': JointState})
    rx.wait_for_publishers()
    for topic in rx.types:
        rx.wait_for(topic, 500)  # matched and streaming
    return {'/mw_suite/joint_states': suite, '/mw_user/joint_states': user}, rx


def wakes_per_message(simulators, topic: str) -> float:
    processes, rx = simulators
    pid = processes[topic].process.pid
    start, wakes = rx.count(topic), event_thread_wakes(pid)
    rx.wait_for(topic, start + MESSAGES, timeout=30.0)
    return (event_thread_wakes(pid) - wakes) / (rx.count(topic) - start)


def test_the_suites_writer_wakes_its_event_thread_a_tenth_as_often(simulators):
    suite = wakes_per_message(simulators, '/mw_suite/joint_states')
    user = wakes_per_message(simulators, '/mw_user/joint_states')
    print(f'dds.ev wakes per joint state: suite profile {suite:.2f}, user profile {user:.2f}')
    assert suite < 0.5, f'{suite:.2f} wakes a message with the suite profile'
    # the user's profile (no NACK suppression) was kept: Fast DDS's wake per sample
    # (1.4-2.5 here); had the suite's replaced it, both would be alike
    assert user > 2.0 * suite, f'{user:.2f} wakes a message: was the user profile replaced?'
    processes, _ = simulators
    for process in processes.values():
        assert 'XMLPARSER' not in process.output(), process.output()[-2000:]
