"""Across hosts: the suite split over two machines on DDS, a partition and its heal.

Two test hosts (test/two_hosts.py: network namespaces joined by a veth pair, UDP only):
the robot host runs ``launch.sh --nodes simulator,state --record``, the control host
``launch.sh --nodes reference,controller,kinematics,dynamics --record``, each in one
scara_container on the wall clock (partitions are about real time). One run, in
order: 15 s of the loop over the link, then the link cut for 0.5 s, 3 s and 10 s,
each followed by 10 s (12 s after the long one). Both hosts run the suite's Fast DDS
profile with a participant lease of 6 s (scara_testing.lease; Fast DDS's default is
20 s, which scripts/bench/hosts.py cuts past): the two short cuts end within the
lease, the long one after it (the peers are forgotten and must find each other
again). Both bags are judged afterwards, by log time (each host's receive time; one
kernel clock).
"""
from __future__ import annotations

import dataclasses
import os
import signal
import time

import numpy as np
import pytest
from conftest import ROOT
from scara_testing.lease import short_lease_profile
from scara_testing.two_hosts import MS, TwoHosts, in_window, read_bag, stamp_ns, tracking_rms

pytestmark = [pytest.mark.ros, pytest.mark.skipif(
    os.geteuid() != 0, reason='two network namespaces need root (CI runs as root)')]
LAUNCH = ROOT / 'scripts' / 'launch.sh'
ROBOT = ('--nodes', 'simulator,state')
CONTROL = ('--nodes', 'reference,controller,kinematics,dynamics')
WARM_UP = 10.0  # s: discovery and the first transient
LOOP = 15.0  # s of the loop over the link
CUTS = (0.5, 3.0, 10.0)  # s
AFTER = {0.5: 10.0, 3.0: 10.0, 10.0: 12.0}  # s after each heal
BACK_WITHIN = {0.5: 5.0, 3.0: 5.0, 10.0: 8.0}  # s: tracking back after the heal
LEASE, ANNOUNCED = 6.0, 1.0  # s: a participant's lease, announced every second


@dataclasses.dataclass
class Cut:
    """One cut, on the wall clock (ns): the link is surely down from ``cut`` (`ip link set
    down` returned) to ``heal`` (before `up` is asked); it may be from ``asked`` to
    ``healed``. A loaded machine once took part of a 0.5 s cut's window to run the ip
    command, and the arm was still braking in what the test took for the held window."""
    length: float  # s
    asked: int
    cut: int
    heal: int
    healed: int


@dataclasses.dataclass
class Run:
    loop: tuple[int, int]  # wall ns: the 15 s of loop judged
    cuts: list['Cut']
    robot: dict
    control: dict
    logs: dict  # 'robot' | 'control': the container's log
    codes: dict  # the launchers' exit codes


@pytest.fixture(scope='module')
def run(tmp_path_factory) -> Run:
    tmp = tmp_path_factory.mktemp('hosts')
    hosts = TwoHosts()  # refuses, saying why, where it cannot make the hosts
    try:
        launchers = {}
        lease = {'FASTRTPS_DEFAULT_PROFILES_FILE': str(short_lease_profile(
            tmp / 'lease.xml', LEASE, ANNOUNCED))}
        for name, nodes in (('robot', ROBOT), ('control', CONTROL)):
            launchers[name] = hosts.start(name, [LAUNCH, *nodes, '--record', tmp / f'{name}-bag',
                                                 '--log-dir', tmp / f'{name}-logs'],
                                          open(tmp / f'{name}.out', 'w'), env=lease)
        time.sleep(WARM_UP)
        start = time.time_ns()
        time.sleep(LOOP)
        loop = (start, time.time_ns())
        cuts = []
        for length in CUTS:
            for name, launcher in launchers.items():
                assert launcher.poll() is None, (tmp / f'{name}.out').read_text()
            # the window is when the link is surely down: from the moment `ip link set down`
            # has returned to the one before `up` is asked (a loaded machine once took part
            # of a 0.5 s cut's window to run the ip command, and the arm was still braking)
            asked = time.time_ns()
            hosts.cut()
            cut = time.time_ns()
            time.sleep(length)
            heal = time.time_ns()
            hosts.heal()
            cuts.append(Cut(length, asked, cut, heal, time.time_ns()))
            time.sleep(AFTER[length])
        for name, launcher in launchers.items():
            assert launcher.poll() is None, (tmp / f'{name}.out').read_text()
            launcher.send_signal(signal.SIGTERM)  # the launcher stops its container
        codes = {name: launcher.wait(60) for name, launcher in launchers.items()}
    finally:
        hosts.close()
    logs = {name: (tmp / f'{name}-logs' / 'scara_container.log').read_text(errors='replace')
            for name in launchers}
    return Run(loop, cuts, read_bag(tmp / 'robot-bag'), read_bag(tmp / 'control-bag'), logs,
               codes)


def missing_stamps(messages) -> np.ndarray:
    """The 1 ms stamps absent between the first and the last of ``messages``."""
    stamps = np.unique([stamp_ns(m) for m in messages])
    expected = np.arange(stamps[0], stamps[-1] + 1, MS)
    return np.setdiff1d(expected, stamps)


def test_both_hosts_stop_cleanly_and_no_node_died(run):
    # every launcher alive at each cut and at the end (the fixture asserts it), exit 0
    assert run.codes == {'robot': 0, 'control': 0}, run.logs


def test_the_loop_over_the_link_loses_nothing_and_tracks_within_1e_3(run):
    """Nothing lost on the link either way; the controller answers every joint state
    but the stale ones of a backlog (it answers the newest), which it says."""
    start, end = run.loop
    states = in_window(run.control['/scara/joint_states'], start, end)
    assert len(states) > 0.9 * (end - start) / MS
    assert missing_stamps(states).size == 0  # every joint state crossed the link
    # every one was answered, but for the stale ones of a backlog (the controller answers
    # the newest: a few, and said), and every answer crossed back to the robot host
    stamps = {stamp_ns(m) for m in states}
    sent = stamps & {stamp_ns(m) for _, m in run.control['/scara/controller_state']}
    received = {stamp_ns(m) for _, m in run.robot['/scara/controller_state']}
    assert sent <= received, f'{len(sent - received)} answers did not cross back'
    # the rule (stale_after 5 ms): of the states waiting together, those within 5 ms of
    # the newest are answered, so a run of skipped states ends 6 ms before the newest of
    # its backlog: the 6 states after each run are all answered
    ordered = sorted(stamps)
    answered = [t in sent for t in ordered]
    ends = [k for k in range(len(ordered) - 6) if not answered[k] and answered[k + 1]]
    assert all(all(answered[k + 1:k + 7]) for k in ends), \
        [(ordered[k] - start) * 1e-9 for k in ends if not all(answered[k + 1:k + 7])]
    assert all(answered) or 'stale joint states skipped' in run.logs['control']
    rms = tracking_rms(run.robot, start, end)
    assert np.all(rms <= 1e-3), f'tracking RMS {rms} over the link'


@pytest.mark.parametrize('index', range(len(CUTS)), ids=[f'{c:g}s' for c in CUTS])
def test_a_cut_holds_the_arm_and_tracking_comes_back(run, index):
    length, asked, cut, heal, healed = dataclasses.astuple(run.cuts[index])
    # while cut: the simulator's command_timeout (0.1 s), then its brake stops the arm
    # (at the sine's peak speed joint 2 needs ~0.03 rad within its effort limit) and
    # holds it: from 0.4 s on, it moves by less than 5e-3
    held = in_window(run.robot['/scara/joint_states'], cut + 400 * MS, heal)
    q = np.array([m.position for m in held])
    assert len(q) > 0.8 * (heal - cut - 400 * MS) / MS  # (ticks skipped after a stall
    # aside: on one core a 15 ms stall is a tenth of the 0.5 s cut's window)
    spread = q.max(axis=0) - q.min(axis=0)
    assert np.all(spread <= 5e-3), f'the arm moved by {spread} while the link was cut'
    # tracking is back: from BACK_WITHIN after the heal, the RMS is within 1e-3 in three
    # of the four half seconds. One may hold the transient of a stall of the loaded
    # machine, which is not the cut's doing (the simulator integrates a stall's periods
    # open loop, under the effort it last had; a CI run once saw 1.2e-3 over the 2 s,
    # where a calm run's half seconds hold < 2e-4); a link still down or a stream not
    # back fails all four
    back = healed + int(BACK_WITHIN[length] * 1e9)
    halves = np.array([tracking_rms(run.robot, start, start + 500 * MS)
                       for start in back + 500 * MS * np.arange(4)])
    assert np.sum(np.all(halves <= 1e-3, axis=1)) >= 3, \
        f'RMS per half second from {BACK_WITHIN[length]} s after the heal:\n{halves}\n' \
        f'the hosts then said:\n{since(run.logs["robot"], back, back + 2 * 10**9)}\n' \
        f'{since(run.logs["control"], back, back + 2 * 10**9)}'
    # the control host's bag holds every joint state outside the cut: from the end of
    # the previous cut's recovery (judged by its own case) to the end of this one's
    before = run.cuts[index - 1] if index else None
    previous = (before.healed + int(BACK_WITHIN[before.length] * 1e9) if before
                else run.loop[0])
    states = [m for t, m in run.control['/scara/joint_states']
              if previous <= t <= healed + int(AFTER[length] * 1e9) - 10**9]
    missing = missing_stamps(states)
    assert missing.size, 'nothing was lost while the link was cut?'
    assert missing.min() >= asked - 200 * MS and missing.max() <= back, \
        f'lost from {(missing.min() - asked) * 1e-9:+.3f} s to ' \
        f'{(missing.max() - asked) * 1e-9:+.3f} s'


def since(log: str, start_ns: int, end_ns: float = float('inf')) -> str:
    """The lines of a node log stamped from ``start_ns`` to ``end_ns`` (the start-up before
    the loop window, a discovery race, is judged elsewhere)."""
    kept = []
    for line in log.splitlines():
        parts = line.split('] [', 2)
        try:
            stamp = float(parts[1])
        except (IndexError, ValueError):
            continue
        if start_ns <= stamp * 1e9 <= end_ns:
            kept.append(line)
    return '\n'.join(kept)


def test_the_simulator_and_the_controller_say_each_loss_once_and_each_return(run):
    robot, control = (since(run.logs[name], run.loop[0]) for name in ('robot', 'control'))
    assert robot.count('effort_command stream lost') == len(CUTS), robot[-3000:]
    assert robot.count('effort_command stream back after') == len(CUTS), robot[-3000:]
    assert control.count('safe output (gravity): no joint state for') == len(CUTS), \
        control[-3000:]


def test_the_control_hosts_recorder_says_each_gap_once_with_its_length(run):
    lines = [x for x in run.logs['control'].splitlines()
             if '/scara/joint_states: a gap of' in x]
    assert len(lines) == len(CUTS), lines
    for cut, line in zip(run.cuts, lines):
        gap, length = float(line.split('a gap of ')[1].split(' s')[0]), cut.length
        assert length <= gap + 0.1 and gap <= length + BACK_WITHIN[length], (length, line)
