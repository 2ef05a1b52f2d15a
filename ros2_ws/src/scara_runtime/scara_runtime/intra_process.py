"""Intra-process delivery for nodes hosted in one process (rclpy has none; rclcpp does).

Between two nodes of one process a message still costs a serialization, a DDS
write, a wake-up and a take, ~160 us of CPU per hop here at 1 kHz (DESIGN §4):
a three-node loop in one process spent 0.8 core on it. ``connect`` wires every
publisher of the hosted nodes to the subscriptions of the same topic and type
among them: the subscriber's callback is called with the published message
object, synchronously, and its DDS subscription is destroyed so nothing is
delivered twice. The DDS write still happens whenever a subscriber outside
the process is matched (recorders, observers, other stacks), so the topic
looks the same from outside. The other volatile publishers of the hosted nodes
write only when a subscriber is matched too: with nobody listening, rclpy would
still convert and serialize every message (~30 us of a 1 kHz tick here). What is
written goes as runtime.cdr's bytes, ~10 us a write cheaper than rclpy's conversion
of the message object. runtime.startup gives a node in a process of its own the
same publishers (``connect(nodes, wire=False)``: no in-process delivery).

Hosted consumers of bytes (the recorder's and the bridge's raw subscriptions,
bag.raw_topics) are fed the same way, ``attach_raw``: a topic whose every
publisher is hosted is serialized once per message, in Python (runtime.cdr:
rmw's exact bytes), and the bytes go to each raw consumer and, when an outside
subscriber is matched, to DDS as a serialized publish; no DDS write or take
is spent on the hosted consumers. A latched (transient-local) publisher's fan-out
always writes to DDS (its history serves the late subscribers outside) and keeps its
newest message's bytes, which a raw consumer attaching later gets at once: Fast DDS
does not always hand a writer's history to a late reader of the same participant
(eProsima/Fast-DDS#3822), and the bridge's /tf_static never came on a one-core run.
The TimeSources of the hosted nodes (use_sim_time) hear the simulator's /clock as one
call that sets all their clocks (runtime.clock_setter). As with the subscriptions
above, a publisher that appears outside the process later, on a topic already fed
in-process, is not heard by the hosted subscriptions; a raw consumer (bag.raw_topics)
is moved to DDS then (``detach_raw``), so a recorder hears it.

Callbacks get the publisher's message object: they must not keep or modify it
(the suite's nodes copy what they keep into arrays). A callback that raises is
logged by the subscriber's node and the publisher goes on.

A message between two hosted nodes is built by one and read back into arrays by the
other at every tick: in a lockstep cell of four arms that was a third of the tick.
So a stream may go as its *values* instead (``publish_values``): a hosted subscription
with a ``values_callback`` attribute gets the publisher's values, and the message is
built (``build()``) only for those that need it, a raw consumer, an outside subscriber
or a hosted subscription without one. The values of a type are what the message
holds, in joint order: JointState and JointSetpoint (stamp ns, joint names as a tuple,
then the three arrays of the message, in its order), Float64MultiArray (the data as an
array). They are handed over: the publisher does not touch them again, and the
subscriber checks them as it checks a message, keeps them if it likes, and never
modifies them.
"""
from __future__ import annotations

import time
import traceback

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy
from rclpy.subscription import Subscription

from .cdr import encoder
from .clock_setter import set_from_clock, time_source_of
from .throttled_log import ThrottledLog

#: topic: the fan-outs of its hosted publishers (one process, one container)
_HOSTED: dict[str, list['Fanout']] = {}
#: raw deliveries held until the executor's tick is over (see deliver_after_ticks)
_deferred: list | None = None


def deliver_after_ticks():
    """Hold raw deliveries until the returned ``flush()`` is called (the executor calls it
    after each round of ticks): a bridge then hands its server a tick's messages at once,
    which its threads send in one wake (half their CPU, bench.sh see)."""
    global _deferred
    _deferred = pending = []

    def flush() -> None:
        for data, info, consumers in pending:
            for deliver in consumers:
                deliver(data, info)
        pending.clear()
    return flush


def _local_callback(node: Node, callback):
    log = ThrottledLog(node.get_logger())

    def deliver(*args) -> None:
        try:
            callback(*args)
        except Exception:
            if node.context.ok():
                log.error('intra', f'intra-process callback failed:\n{traceback.format_exc()}')
    return deliver


def _with_info(sub):
    """The subscription's callback as one of the message alone: one that takes rmw's
    message info too gets this instant as both timestamps (in-process: nothing late)."""
    callback = sub.callback
    if sub._callback_type is not Subscription.CallbackType.WithMessageInfo:
        return callback

    def with_info(msg) -> None:
        now = time.time_ns()
        callback(msg, {'source_timestamp': now, 'received_timestamp': now})
    return with_info


class Fanout:
    """A hosted publisher's ``publish``: to its in-process subscribers (message objects),
    its in-process raw consumers (bytes, serialized once) and DDS when an outside
    subscriber is matched."""

    def __init__(self, node: Node, publisher, local: list, values: list | None = None) -> None:
        self.node = (node.get_name(), node.get_namespace())
        self.msg_type = publisher.msg_type
        self.local = local
        values = values or [None] * len(local)  # each local's values delivery, or None
        self._message_locals = [d for d, v in zip(local, values) if v is None]
        self._values_locals = [v for v in values if v is not None]
        self.raw: list = []
        self._by_callback: dict = {}  # id(callback): its deliver, in raw
        try:
            self.encode = encoder(self.msg_type)
        except ValueError:  # a type runtime.cdr cannot write: rclpy converts it
            self.encode = None
        self.sequence = 0
        # rclpy's handle itself: Publisher.publish's checks and context manager cost
        # ~10 us a call in a 1 kHz loop here; the executor never destroys it while ticking
        handle = publisher.handle
        self._dds_publish = publisher.publish
        self._dds_publish_bytes = handle.publish_raw
        self._matched = handle.get_subscription_count
        self.latched = publisher.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
        self.last = None  # latched: the newest (bytes, info), for raw consumers to come
        publisher.publish = self._publish_latched if self.latched else self.publish
        publisher.scara_fanout = self  # (for listened)

    def listened(self) -> bool:
        """Whether a message published now reaches anyone: a hosted subscription or raw
        consumer, or a subscriber outside the process (a latched topic: always, for its
        history)."""
        return bool(self.latched or self.local or self.raw or self._matched())

    def add_raw(self, node: Node, callback) -> bool:
        """Feed ``callback(data, info)`` (info as rclpy gives a raw subscription: rmw's
        timestamps and sequence numbers); False if the type cannot be encoded here."""
        if self.encode is None:
            return False
        deliver = _local_callback(node, callback)
        self.raw.append(deliver)
        self._by_callback[id(callback)] = deliver
        if self.last is not None:  # latched: what DDS's history gives a late subscriber
            deliver(*self.last)
        return True

    def remove_raw(self, callback) -> None:
        """``callback`` is fed no more (its consumer takes the topic over DDS now)."""
        deliver = self._by_callback.pop(id(callback), None)
        if deliver is not None:
            self.raw = [d for d in self.raw if d is not deliver]

    def _info(self) -> dict:
        now = time.time_ns()
        self.sequence += 1
        return {'source_timestamp': now, 'received_timestamp': now,
                'publication_sequence_number': self.sequence,
                'reception_sequence_number': self.sequence}

    def _publish_latched(self, msg) -> None:
        """A latched topic (seldom published): to DDS whoever is matched, for its history,
        and its bytes kept for the raw consumers that attach later."""
        self._dds_publish(msg)
        if self.encode is not None:
            self.last = (self.encode(msg), self._info())
            for deliver in self.raw:
                deliver(*self.last)
        for deliver in self.local:
            deliver(msg)

    def publish(self, msg) -> None:
        self._outside(msg, self._matched())
        for deliver in self.local:
            deliver(msg)

    def publish_values(self, values: tuple, build) -> None:
        """The values to the hosted subscriptions that take them; ``build()``'s message,
        built only if someone needs it, to the others, the raw consumers and DDS."""
        matched = self._matched()
        if matched or self.raw or self._message_locals:
            msg = build()
            self._outside(msg, matched)
            for deliver in self._message_locals:
                deliver(msg)
        for deliver in self._values_locals:
            deliver(*values)

    def _outside(self, msg, matched: int) -> None:
        """``msg`` to the raw consumers, and to DDS when someone outside is ``matched``."""
        if self.raw:
            data = self.encode(msg)
            if matched:  # someone outside the process listens
                self._dds_publish_bytes(data)
            info = self._info()
            if _deferred is not None:
                _deferred.append((data, info, self.raw))
            else:
                for deliver in self.raw:
                    deliver(data, info)
        elif matched:  # bytes: rmw takes them as they are, cheaper than rclpy's
            if self.encode is None:  # conversion of the message object
                self._dds_publish(msg)
            else:
                self._dds_publish_bytes(self.encode(msg))


def connect(nodes: list[Node], wire: bool = True) -> list[str]:
    """Wire same-topic publishers and subscriptions of ``nodes``; returns the topics wired.
    With ``wire`` False nothing is delivered in-process: the volatile publishers only get
    their fan-out's DDS path (written when matched, as runtime.cdr's bytes), which is
    what a node in a process of its own uses."""
    wired = []
    _HOSTED.clear()
    # the hosted subscriptions a hosted publisher feeds, taken once per (topic, type): a
    # topic of several publishers (/diagnostics) feeds each of them from every publisher
    fed: dict[tuple, tuple[list, list]] = {}  # (topic, type): (deliveries, time sources)
    if wire:
        published = {(p.topic_name, p.msg_type) for node in nodes for p in node.publishers}
        for other in nodes:
            for sub in list(other.subscriptions):
                key = (sub.topic_name, sub.msg_type)
                if sub.raw or key not in published or getattr(sub, 'over_dds', False):
                    continue
                deliveries, clocks = fed.setdefault(key, ([], []))
                source = time_source_of(sub)
                if source is not None:  # a node's TimeSource: set with the others
                    clocks.append(source)
                else:
                    values = getattr(sub, 'values_callback', None)
                    deliveries.append((_local_callback(other, _with_info(sub)), None if
                                       values is None else _local_callback(other, values)))
                other.destroy_subscription(sub)
    for node in nodes:
        for publisher in list(node.publishers):
            deliveries, clocks = fed.get((publisher.topic_name, publisher.msg_type), ([], []))
            local = [message for message, _ in deliveries]
            values = [taking for _, taking in deliveries]
            if clocks:  # every hosted clock set at once, before any other consumer
                local.insert(0, _local_callback(node, set_from_clock(clocks)))
                values.insert(0, None)
            if local:
                wired.append(publisher.topic_name)
            if local or publisher.qos_profile.durability in (DurabilityPolicy.VOLATILE,
                                                             DurabilityPolicy.TRANSIENT_LOCAL):
                _HOSTED.setdefault(publisher.topic_name, []).append(
                    Fanout(node, publisher, local, values))
    return wired


def publish_values(publisher, values: tuple, build) -> None:
    """Publish ``values`` (the module docstring says what they are for each type) on
    ``publisher``: handed as they are to the hosted subscriptions that take values, and
    ``build()``, the message they make, to everyone else, built only if someone is
    there. A publisher without a fan-out (or a latched one) publishes ``build()``."""
    fanout = getattr(publisher, 'scara_fanout', None)
    if fanout is None or fanout.latched:
        publisher.publish(build())
    else:
        fanout.publish_values(values, build)


def listened(publisher) -> bool:
    """Whether ``publisher``'s next message reaches anyone (Fanout.listened; True for a
    publisher without a fan-out): a node may leave a message nobody hears unbuilt (the
    controller's controller_state, ten arrays a tick), and build it again from the tick
    an outside subscriber appears."""
    fanout = getattr(publisher, 'scara_fanout', None)
    return True if fanout is None else fanout.listened()


def over_dds(subscription: Subscription) -> Subscription:
    """Leave ``subscription`` on DDS, never fed in-process: it hears the publishers outside
    the process too, whenever they appear (the black box's /diagnostics)."""
    subscription.over_dds = True
    return subscription


def local_subscriptions(topic: str) -> int:
    """How many subscriptions of this process are fed ``topic`` in-process (their DDS
    subscriptions are gone: a publisher's matched count does not see them)."""
    return max((len(f.local) for f in _HOSTED.get(topic, ())), default=0)


def attach_raw(node: Node, topic: str, msg_type, publishers, callback) -> bool:
    """Feed ``callback(data, info)`` the bytes of ``topic`` in-process if every one of its
    ``publishers`` (rclpy's TopicEndpointInfo) is a hosted publisher of ``msg_type`` (a
    latched one's newest message comes at once); False (subscribe over DDS instead)
    otherwise."""
    fanouts = _HOSTED.get(topic, [])
    if (not fanouts or len(publishers) != len(fanouts)
            or any(f.msg_type is not msg_type for f in fanouts)
            or {(p.node_name, p.node_namespace) for p in publishers} != {f.node for f in fanouts}):
        return False
    return all(f.add_raw(node, callback) for f in fanouts)


def detach_raw(topic: str, callback) -> None:
    """Undo ``attach_raw``: ``callback`` gets ``topic`` in-process no more."""
    for fanout in _HOSTED.get(topic, ()):
        fanout.remove_raw(callback)


def all_hosted(topic: str, publishers) -> bool:
    """Every one of ``publishers`` (TopicEndpointInfo) is a hosted publisher of ``topic``."""
    hosted = {f.node for f in _HOSTED.get(topic, ())}
    return all((p.node_name, p.node_namespace) in hosted for p in publishers)
