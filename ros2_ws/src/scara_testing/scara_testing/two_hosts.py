"""Two test hosts on one machine: network namespaces joined by a veth pair.

Each host is a network namespace of its own with one end of the pair, on private
addresses nothing else uses (10.213.7.1 and .2, a /30); ``cut()`` takes the link
down and ``heal()`` brings it back, as a pulled cable would. Processes are started
in a host with ``ip netns exec`` and the environment DDS needs there:
- FASTDDS_BUILTIN_TRANSPORTS=UDPv4: both namespaces see one /dev/shm, and Fast
  DDS's shared-memory transport would carry the data past a cut link (the test
  would lie);
- ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET and ROS_STATIC_PEERS=<the other host>:
  the test session runs on LOCALHOST, which would never leave the namespace;
- the session's ROS_DOMAIN_ID.
Making namespaces takes root (CI runs as root): ``TwoHosts()`` raises HostsError
saying why when it cannot, and ``close()`` removes everything it made. Below it, what
the hosts' bags hold (test_hosts.py and scripts/bench/hosts.py read them alike).
"""
from __future__ import annotations

import os
import pathlib
import signal
import struct
import subprocess
import types

import numpy as np

ADDRESSES = ('10.213.7.1', '10.213.7.2')
MS = 1_000_000


class HostsError(RuntimeError):
    """The two hosts cannot be made here (not root, no ``ip netns``)."""


def _ip(*args: str) -> None:
    result = subprocess.run(['ip', *args], capture_output=True, text=True, timeout=10)
    if result.returncode != 0:
        raise HostsError(f'ip {" ".join(args)}: {result.stderr.strip()}')


class TwoHosts:
    """Hosts ``names[0]`` and ``names[1]``, joined by one veth link."""

    def __init__(self, names=('robot', 'control')) -> None:
        if os.geteuid() != 0:
            raise HostsError('two network namespaces need root (CI runs as root): run the '
                             'tests as root, or leave test_hosts.py out')
        tag = os.getpid() % 100000
        self.names = names
        self.namespaces = {name: f'scara-{name}-{tag}' for name in names}
        self.devices = {name: f'sc{name[0]}{tag}' for name in names}
        self.address = dict(zip(names, ADDRESSES))
        self.processes: list[subprocess.Popen] = []
        made = []
        try:
            for name in names:
                _ip('netns', 'add', self.namespaces[name])
                made.append(name)
            a, b = names
            _ip('link', 'add', self.devices[a], 'type', 'veth', 'peer', 'name', self.devices[b])
            for name in names:
                ns, dev = self.namespaces[name], self.devices[name]
                _ip('link', 'set', dev, 'netns', ns)
                _ip('-n', ns, 'addr', 'add', f'{self.address[name]}/30', 'dev', dev)
                _ip('-n', ns, 'link', 'set', 'lo', 'up')
                _ip('-n', ns, 'link', 'set', dev, 'up')
                # DDS discovery's multicast (239.255.0.1) goes out on the link
                _ip('-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', dev)
        except HostsError:
            for name in made:
                subprocess.run(['ip', 'netns', 'del', self.namespaces[name]],
                               capture_output=True, timeout=10)
            raise

    def environment(self, name: str) -> dict:
        peer = next(n for n in self.names if n != name)
        env = dict(os.environ)
        env.update(FASTDDS_BUILTIN_TRANSPORTS='UDPv4', ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET',
                   ROS_STATIC_PEERS=self.address[peer])
        return env

    def start(self, name: str, command: list[str], log, env: dict | None = None
              ) -> subprocess.Popen:
        """``command`` on host ``name`` (its own process group), output to ``log``;
        ``env``: variables added to the host's environment."""
        process = subprocess.Popen(['ip', 'netns', 'exec', self.namespaces[name],
                                    *map(str, command)],
                                   env={**self.environment(name), **(env or {})},
                                   stdout=log, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL, start_new_session=True)
        self.processes.append(process)
        return process

    def cut(self) -> None:
        _ip('-n', self.namespaces[self.names[0]], 'link', 'set', self.devices[self.names[0]],
            'down')

    def heal(self) -> None:
        _ip('-n', self.namespaces[self.names[0]], 'link', 'set', self.devices[self.names[0]],
            'up')
        _ip('-n', self.namespaces[self.names[0]], 'route', 'replace', '224.0.0.0/4', 'dev',
            self.devices[self.names[0]])

    def close(self) -> None:
        for process in self.processes:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGTERM)
        for process in self.processes:
            try:
                process.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        for name in self.names:  # the veth pair goes with its namespaces
            subprocess.run(['ip', 'netns', 'del', self.namespaces[name]], capture_output=True,
                           timeout=10)


class Stamped:
    """A message of which only the header's stamp is read (``header.stamp.sec`` and
    ``.nanosec``, as ``stamp_ns`` reads them)."""

    __slots__ = ('header',)

    def __init__(self, sec: int, nanosec: int) -> None:
        self.header = types.SimpleNamespace(stamp=types.SimpleNamespace(sec=sec,
                                                                        nanosec=nanosec))


def _stamp_only(data: bytes) -> Stamped:
    """The header stamp of a message that starts with a std_msgs/Header, read by hand from
    its CDR: the 4-byte encapsulation header, then builtin_interfaces/Time's int32 sec and
    uint32 nanosec (rclpy's whole ControllerState is ~40 us here, this ~1)."""
    return Stamped(*struct.unpack_from('<iI', data, 4))


def read_bag(directory: pathlib.Path) -> dict:
    """topic: [(log time ns, message)] of the bag's joint states and references, and of its
    controller states with only their stamps read (all the tests ask of them)."""
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message
    from scara_interfaces.msg import JointSetpoint
    from sensor_msgs.msg import JointState

    decode = {'/scara/joint_states': lambda data: deserialize_message(data, JointState),
              '/scara/reference': lambda data: deserialize_message(data, JointSetpoint),
              '/scara/controller_state': _stamp_only}
    found = {topic: [] for topic in decode}
    for path in sorted(directory.glob('*.mcap')):
        with open(path, 'rb') as stream:
            for _, channel, message in make_reader(stream).iter_messages(topics=list(decode)):
                found[channel.topic].append((message.log_time,
                                             decode[channel.topic](message.data)))
    return found


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def in_window(messages, start_ns, end_ns):
    return [m for t, m in messages if start_ns <= t <= end_ns]


def tracking_rms(bag: dict, start_ns: int, end_ns: int) -> np.ndarray:
    """RMS of reference - position over the joint states logged in the window, the
    reference interpolated at each state's stamp (the two publishers' grids may differ by
    a fraction of a period: linear interpolation costs < 2e-6 at the sine's speeds)."""
    states = in_window(bag['/scara/joint_states'], start_ns, end_ns)
    refs = sorted(((stamp_ns(m), m.position) for _, m in bag['/scara/reference']),
                  key=lambda x: x[0])
    t_ref = np.array([s for s, _ in refs], dtype=float)
    q_ref = np.array([q for _, q in refs])
    t = np.array([stamp_ns(m) for m in states], dtype=float)
    q = np.array([m.position for m in states])
    inside = (t >= t_ref[0]) & (t <= t_ref[-1])
    error = np.column_stack([np.interp(t[inside], t_ref, q_ref[:, k]) for k in range(4)]) \
        - q[inside]
    assert len(error) > 0.5 * (end_ns - start_ns) / MS, f'only {len(error)} states'
    return np.sqrt(np.mean(error ** 2, axis=0))
