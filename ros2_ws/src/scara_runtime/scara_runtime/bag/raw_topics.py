"""Raw subscriptions to the suite's topics as their publishers appear, for the recorder and
the Foxglove bridge: serialized bytes (never deserialized: rclpy's serialize_message adds
stray bytes here, DESIGN §4), with the QoS the publishers offer (reliable when they all
are, transient-local when they all are) and a 1000-message queue; each topic's type, its
ros2msg definition (bag.mcap_writer) and type hash come with it.

By default a node takes every topic under its namespace and ``/tf``, ``/tf_static``
(with robot_description they make a scene: Foxglove draws the arm moving), except the
hidden ones (a name token starting with ``_``: an action's ``_action/status`` and
``_action/feedback``), as ``ros2 bag record`` does unless ``--include-hidden-topics``.
A topic that cannot be taken (no definition of its type here) is named once, and not
looked at again.
Hosted in the scara_container beside the publishers of a topic, a node gets its
bytes in-process instead (runtime.intra_process.attach_raw): serialized once, no
DDS write or take. A publisher outside the process that appears later on such a topic
(a test's, another host's /diagnostics) moves it to DDS, said in one line.
Each topic taken is said in one line naming the nodes that offer it. The graph may know a
publisher before the node it belongs to (rmw's ``_NODE_NAME_UNKNOWN_``): the line then
waits, up to NAMES_WAIT_S, for the names; the subscription does not.
"""
from __future__ import annotations

import dataclasses
import os
import time
from typing import Callable

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
from ..intra_process import all_hosted, attach_raw, detach_raw

from .mcap_writer import (INFINITE, BagError, message_definition, share_msg_reader,
                          split_action_type)

_NEVER = ('/rosout', '/parameter_events')
#: Recorded by default beside the namespace's topics: with robot_description they make a
#: bag that opens as a scene (Foxglove draws the arm moving).
_TF = ('/tf', '/tf_static')
_INFINITE_NS = 9223372036854775807
#: How long a topic's line waits for the names of its publishers' nodes (s).
NAMES_WAIT_S = 5.0
_UNKNOWN = '_NODE_NAME_UNKNOWN_'


def _duration(duration) -> dict:
    ns = duration.nanoseconds
    if ns >= _INFINITE_NS or ns < 0:
        return dict(INFINITE)
    sec, nsec = divmod(ns, 1_000_000_000)
    return {'sec': sec, 'nsec': nsec}


def qos_dict(qos: QoSProfile) -> dict:
    """An offered QoS as rosbag2 writes it in offered_qos_profiles."""
    return {'history': qos.history.name.lower(), 'depth': int(qos.depth),
            'reliability': qos.reliability.name.lower(),
            'durability': qos.durability.name.lower(),
            'deadline': _duration(qos.deadline), 'lifespan': _duration(qos.lifespan),
            'liveliness': qos.liveliness.name.lower(),
            'liveliness_lease_duration': _duration(qos.liveliness_lease_duration),
            'avoid_ros_namespace_conventions': bool(qos.avoid_ros_namespace_conventions)}


@dataclasses.dataclass(frozen=True)
class RawTopic:
    """A topic as its publishers offer it."""

    name: str
    type_name: str
    definition: str  # ros2msg, with its dependencies
    offered: list  # offered_qos_profiles, as rosbag2 writes them
    type_hash: str


def hidden(topic: str) -> bool:
    """A hidden topic, as ROS 2 names it: one of its tokens starts with ``_``."""
    return any(token.startswith('_') for token in topic.split('/'))


def default_topics(node: Node, include_hidden: bool = False,
                   extra: tuple[str, ...] = ()) -> Callable[[str], bool]:
    """Every topic under ``node``'s namespace, and /tf and /tf_static (and /clock when the
    node runs on simulated time) and ``extra``; hidden topics only with ``include_hidden``."""
    namespace = node.get_namespace()
    prefix = namespace if namespace.endswith('/') else namespace + '/'
    wide = _TF + (('/clock',) if node.get_parameter('use_sim_time').value else ()) + extra
    return lambda topic: ((topic in wide or topic.startswith(prefix))
                          and not topic.endswith(_NEVER)
                          and (include_hidden or not hidden(topic)))


class RawTopics:
    """Subscribes ``node`` raw to each topic ``wants`` accepts once it has publishers
    (checked every 0.2 s of the steady clock); ``on_topic(topic)`` returns the callback of
    its messages, ``(data: bytes, info: dict)`` with rmw's timestamps and sequence numbers."""

    def __init__(self, node: Node, wants: Callable[[str], bool],
                 on_topic: Callable[[RawTopic], Callable[[bytes, dict], None]],
                 doing: str = 'recording', overrides: dict | None = None) -> None:
        self.node, self.wants, self.on_topic, self.doing = node, wants, on_topic, doing
        self.overrides = overrides or {}  # topic: {reliability, durability, history, depth}
        self.refused: set[str] = set()  # named once, never looked at again
        self.read_msg = share_msg_reader(os.environ.get('AMENT_PREFIX_PATH', '').split(':'))
        self.subscriptions: dict[str, object] = {}
        # topic: (qos, type, callback, publishers seen), fed in-process
        self.in_process: dict[str, tuple] = {}
        self.unnamed: dict[str, tuple[str, float]] = {}  # topic: (its line, since when)
        # the graph is looked at on the steady clock: under simulated time a paused clock
        # would hide new topics, and one flat out would ask the graph many times a second
        node.create_timer(0.2, self.discover, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _say(self, topic: str, head: str, publishers, since: float | None = None) -> None:
        """The topic's line (``head``: offered by ...), now, or once its publishers' nodes
        are named (or NAMES_WAIT_S has passed)."""
        named = [p for p in publishers if p.node_name != _UNKNOWN]
        if len(named) < len(publishers) and (since is None or
                                             time.monotonic() - since < NAMES_WAIT_S):
            self.unnamed[topic] = (head, time.monotonic() if since is None else since)
            return
        self.unnamed.pop(topic, None)
        offers = ', '.join(f'{p.node_namespace.rstrip("/")}/{p.node_name} '
                           f'{p.qos_profile.reliability.name.lower()} '
                           f'{p.qos_profile.durability.name.lower()}' for p in named)
        unknown = len(publishers) - len(named)
        if unknown:
            offers += f'{", " if offers else ""}{unknown} of a node not named on the graph'
        self.node.get_logger().info(f'{head}: offered by {offers}')

    def discover(self) -> None:
        node = self.node
        for topic, (head, since) in list(self.unnamed.items()):
            self._say(topic, head, node.get_publishers_info_by_topic(topic), since)
        for topic, (qos, message_type, callback, count) in list(self.in_process.items()):
            if node.count_publishers(topic) == count:  # (the cheap look, on the loop's
                continue                               # executor when hosted)
            publishers = node.get_publishers_info_by_topic(topic)
            if all_hosted(topic, publishers):
                self.in_process[topic] = (qos, message_type, callback, len(publishers))
                continue
            # a publisher outside the process: the topic is taken over DDS from now on
            detach_raw(topic, callback)
            del self.in_process[topic]
            self.subscriptions[topic] = node.create_subscription(
                message_type, topic, callback, qos, raw=True)
            self._say(topic, f'{self.doing} {topic} over DDS now (a publisher outside the '
                      'process)', publishers)
        for topic, types in node.get_topic_names_and_types():
            if topic in self.subscriptions or topic in self.refused or not self.wants(topic):
                continue
            publishers = node.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            type_name = types[0]
            try:
                definition = message_definition(type_name, self.read_msg)
                message_type = import_type(type_name)
            except (BagError, ImportError, AttributeError, ValueError) as error:
                self.refused.add(topic)
                node.get_logger().warning(f'{topic} not {self.doing.replace("ing", "ed")}: '
                                          f'{error}')
                continue
            reliable = all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                           for p in publishers)
            durable = all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                          for p in publishers)
            forced = self.overrides.get(topic, {})
            reliable = forced.get('reliability', 'reliable' if reliable else '') == 'reliable'
            durable = forced.get('durability', 'transient_local' if durable else '') == \
                'transient_local'
            qos = QoSProfile(
                history=(HistoryPolicy.KEEP_ALL if forced.get('history') == 'keep_all'
                         else HistoryPolicy.KEEP_LAST), depth=int(forced.get('depth', 1000)),
                reliability=(ReliabilityPolicy.RELIABLE if reliable
                             else ReliabilityPolicy.BEST_EFFORT),
                durability=(DurabilityPolicy.TRANSIENT_LOCAL if durable
                            else DurabilityPolicy.VOLATILE))
            found = RawTopic(topic, type_name, definition,
                             [qos_dict(p.qos_profile) for p in publishers],
                             str(publishers[0].topic_type_hash))
            callback = self.on_topic(found)
            if attach_raw(node, topic, message_type, publishers, callback):
                self.subscriptions[topic] = None  # its publishers are hosted beside us
                self.in_process[topic] = (qos, message_type, callback, len(publishers))
                self._say(topic, f'{self.doing} {topic} ({type_name}) in-process', publishers)
                continue
            self.subscriptions[topic] = node.create_subscription(
                message_type, topic, callback, qos, raw=True)
            self._say(topic, f'{self.doing} {topic} ({type_name}), '
                      f'{"latched" if durable else "volatile"}', publishers)


#: An action X's generated messages (pkg/action/X_<part>) as rclpy reaches them from X.
_ACTION_PARTS = {'Goal': ('Goal',), 'Result': ('Result',), 'Feedback': ('Feedback',),
                 'FeedbackMessage': ('Impl', 'FeedbackMessage'),
                 'SendGoal_Request': ('Impl', 'SendGoalService', 'Request'),
                 'SendGoal_Response': ('Impl', 'SendGoalService', 'Response'),
                 'GetResult_Request': ('Impl', 'GetResultService', 'Request'),
                 'GetResult_Response': ('Impl', 'GetResultService', 'Response')}


def import_type(type_name: str):
    package, kind, name = type_name.split('/')
    module = __import__(f'{package}.{kind}', fromlist=[name])
    split = split_action_type(name) if kind == 'action' else None
    if split is not None and not hasattr(module, name):
        found = getattr(module, split[0])
        for attribute in _ACTION_PARTS[split[1]]:
            found = getattr(found, attribute)
        return found
    return getattr(module, name)
