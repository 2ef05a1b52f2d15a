"""bag_recorder: record topics to a rosbag2-compatible MCAP bag (the pip runtime has no
rosbag2; on a full install ``ros2 bag record -s mcap`` does the same).

    bag_recorder OUTPUT_DIR [TOPIC ...] --ros-args -r __ns:=/scara
    bag_recorder --recover OUTPUT_DIR

Subscribes raw (serialized bytes, never deserialized: rclpy's serialize_message
adds stray bytes here, DESIGN §4) to every topic given, or by default to every
topic under the node's namespace and ``/tf``, ``/tf_static`` (so that a bag with
``robot_description`` opens as a scene), as publishers are discovered (checked every
0.2 s), with the QoS the publishers offer (reliable when they all are) and a
1000-message queue. The bag is finished on SIGINT or SIGTERM. After a SIGKILL,
``--recover`` rewrites it from the chunks that reached the disk.
Bag writing itself is bag.mcap_writer (no ROS).
"""
from __future__ import annotations

import os
import sys

from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
from scara_kinematics.core.stamps import NS_PER_S
from scara_kinematics.runtime.startup import StartupError, plain_arguments, report, run
from scara_kinematics.runtime.throttled_log import ThrottledLog

from .mcap_writer import INFINITE, BagError, BagWriter, message_definition, recover, \
    share_msg_reader

_NEVER = ('/rosout', '/parameter_events')
#: Recorded by default beside the namespace's topics: with robot_description they make a
#: bag that opens as a scene (Foxglove draws the arm moving).
_TF = ('/tf', '/tf_static')
_INFINITE_NS = 9223372036854775807


def _duration(duration) -> dict:
    ns = duration.nanoseconds
    if ns >= _INFINITE_NS or ns < 0:
        return dict(INFINITE)
    sec, nsec = divmod(ns, NS_PER_S)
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


class BagRecorder(Node):
    """Thin adapter: raw subscriptions in, scara_dynamics.bag.mcap_writer out."""

    def __init__(self, output: str, topics: list[str]) -> None:
        super().__init__('bag_recorder')
        self.log = ThrottledLog(self.get_logger())
        self.wanted = [self.resolve_topic_name(t) for t in topics]
        try:
            self.bag = BagWriter(output)
        except (BagError, OSError) as error:
            raise StartupError(f'bag {output}: {error}') from None
        self.read_msg = share_msg_reader(os.environ.get('AMENT_PREFIX_PATH', '').split(':'))
        self.recording: dict[str, object] = {}
        self.create_timer(0.2, self.discover)
        what = (', '.join(self.wanted) if self.wanted else
                f'every topic under {self.prefix()}, /tf and /tf_static')
        self.get_logger().info(f'recording {what} to {self.bag.directory}')

    def prefix(self) -> str:
        namespace = self.get_namespace()
        return namespace if namespace.endswith('/') else namespace + '/'

    def wants(self, topic: str) -> bool:
        if self.wanted:
            return topic in self.wanted
        return (topic in _TF or topic.startswith(self.prefix())) and not topic.endswith(_NEVER)

    def discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self.recording or not self.wants(topic):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            type_name = types[0]
            try:
                definition = message_definition(type_name, self.read_msg)
                message_type = _import_type(type_name)
            except (BagError, ImportError, AttributeError, ValueError) as error:
                self.log.warning(topic, f'{topic} not recorded: {error}')
                continue
            offered = [qos_dict(p.qos_profile) for p in publishers]
            reliable = all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                           for p in publishers)
            durable = all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                          for p in publishers)
            qos = QoSProfile(
                history=HistoryPolicy.KEEP_LAST, depth=1000,
                reliability=(ReliabilityPolicy.RELIABLE if reliable
                             else ReliabilityPolicy.BEST_EFFORT),
                durability=(DurabilityPolicy.TRANSIENT_LOCAL if durable
                            else DurabilityPolicy.VOLATILE))
            self.bag.add_topic(topic, type_name, definition, offered,
                               str(publishers[0].topic_type_hash))
            self.recording[topic] = self.create_subscription(
                message_type, topic, self._writer_of(topic), qos, raw=True)
            self.get_logger().info(f'recording {topic} ({type_name})')

    def _writer_of(self, topic: str):
        write = self.bag.write

        def on_message(data: bytes, info: dict) -> None:
            write(topic, data, info['received_timestamp'], info['source_timestamp'],
                  info['publication_sequence_number'])
        return on_message

    def destroy_node(self) -> None:
        metadata = self.bag.close()['rosbag2_bagfile_information']
        counts = ', '.join(f"{t['topic_metadata']['name']} {t['message_count']}"
                           for t in metadata['topics_with_message_count'])
        print(f'[bag_recorder] {self.bag.directory}: {metadata["message_count"]} messages '
              f'({counts or "none"})', flush=True)
        super().destroy_node()


def _import_type(type_name: str):
    package, kind, name = type_name.split('/')
    module = __import__(f'{package}.{kind}', fromlist=[name])
    return getattr(module, name)


USAGE = 'usage: bag_recorder OUTPUT_DIR [TOPIC ...] [--ros-args ...] | --recover OUTPUT_DIR'


def main(args=None) -> int:
    argv = sys.argv if args is None else args
    try:
        plain = plain_arguments(argv)[1:]
    except StartupError as error:
        return report(argv, str(error))
    if plain[:1] == ['--recover']:
        if len(plain) != 2:
            return report(argv, USAGE)
        try:
            metadata = recover(plain[1])['rosbag2_bagfile_information']
        except (BagError, OSError) as error:
            return report(argv, str(error))
        print(f'[bag_recorder] recovered {plain[1]}: {metadata["message_count"]} messages')
        return 0
    if not plain or plain[0].startswith('-') or any(t.startswith('-') for t in plain[1:]):
        return report(argv, USAGE)
    return run(lambda: BagRecorder(plain[0], plain[1:]), argv)


if __name__ == '__main__':
    raise SystemExit(main())
