"""foxglove_bridge: the suite's topics on a Foxglove WebSocket server (foxglove-sdk).

    ros2 run scara_viz foxglove_bridge --ros-args --params-file config/scara.yaml \
        -r __ns:=/scara

Forwards every topic of the suite (under the namespace), ``/tf``, ``/tf_static`` and
``/diagnostics`` (the layout's health panel) as raw CDR with ``ros2msg`` schemas:
subscribed raw (bag.raw_topics) and never decoded, so the Foxglove app's 3D panel
draws the arm from ``robot_description`` and its plots show the topics. The URDF is
also served through the server's asset
handler (``package://scara_description/urdf/scara.urdf``), so the 3D panel needs no
file path. Latched topics (transient-local: robot_description, /tf_static) are
sent again every second of the steady clock, so a client that connects late gets them
too. The server listens on ``host``:``port`` (127.0.0.1:8765) and speaks
subprotocol foxglove.sdk.v1 (clients built for foxglove.websocket.v1 connect when
they offer both).

Security: by default it advertises no client-publish, parameter or service
capability, so a browser tab cannot command the arm. ``allow_client_publish``,
``allow_parameters`` and ``allow_services`` enable them explicitly (they are
advertised only; this bridge forwards nothing back into ROS). It warns when it binds
anything but loopback. Every parameter is read-only.

On /diagnostics (``foxglove_bridge: server``, each ``diagnostics.period``): the topics
bridged, the clients subscribed and their channel subscriptions, and the messages forwarded
in the period (WARN while no topic of the suite is found).
"""
from __future__ import annotations

import foxglove
from foxglove.websocket import ServerListener
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from scara_description.core.urdf import urdf_text
from scara_description.robot_parameters import declare_robot
from scara_runtime.bag.raw_topics import RawTopic, RawTopics, default_topics
from scara_runtime.diagnostics import OK, WARN, Diagnostics
from scara_runtime.parameters import declare, declare_host
from scara_runtime.startup import StartupError, run

from ..core.parameters import BRIDGE, CAPABILITIES

URDF_URI = 'package://scara_description/urdf/scara.urdf'


class Subscriptions(ServerListener):
    """The clients' channel subscriptions, as the server reports them (its threads)."""

    def __init__(self) -> None:
        self.held: set[tuple[int, int]] = set()  # (client id, channel id)

    def on_subscribe(self, client, channel) -> None:
        self.held.add((client.id, channel.id))

    def on_unsubscribe(self, client, channel) -> None:
        self.held.discard((client.id, channel.id))


class FoxgloveBridge(Node):
    """Thin adapter: raw subscriptions in, Foxglove channels out (bytes as published)."""

    def __init__(self, **options) -> None:  # options: rclpy Node's (context, ...)
        super().__init__('foxglove_bridge', **options)
        description = declare_robot(self)
        host = declare_host(self, BRIDGE['host'], 'other machines can see the suite')
        port = declare(self, BRIDGE['port'])
        capabilities = [getattr(foxglove.Capability, capability)
                        for name, capability in CAPABILITIES.items()
                        if declare(self, BRIDGE[name])]
        if capabilities:
            self.get_logger().warning('advertising ' + ', '.join(c.name for c in capabilities)
                                      + ' (enabled by parameter)')
        self.urdf = urdf_text(description).encode()
        self.client_subscriptions = Subscriptions()
        self.sent = self.sent_total = 0
        try:
            self.server = foxglove.start_server(
                name='scara', host=host, port=port, capabilities=capabilities,
                supported_encodings=['cdr'] if capabilities else None,
                asset_handler=self.asset, server_listener=self.client_subscriptions)
        except RuntimeError as error:
            raise StartupError(f'the Foxglove server on {host}:{port} did not start: '
                               f'{error}') from None
        self.channels: dict[str, foxglove.Channel] = {}
        self.latched: dict[str, tuple[bytes, int]] = {}  # topic: (its last message, time)
        # /diagnostics too: the layout's health panel reads it
        self.topics = RawTopics(self, default_topics(self, extra=('/diagnostics',)),
                                self.channel_of, 'bridging')
        # a client connects on the wall clock: repeated also while simulated time stands
        self.create_timer(1.0, self.repeat_latched, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.url = f'ws://{host}:{port}'
        self.diagnostics = Diagnostics(self)
        self.diagnostics.add('server', self.check)
        print(f'[foxglove_bridge] Foxglove: open a connection to {self.url}', flush=True)
        self.get_logger().info(f'Foxglove WebSocket server on {self.url}')

    def asset(self, uri: str) -> bytes | None:
        return self.urdf if uri == URDF_URI else None

    def channel_of(self, topic: RawTopic):
        channel = foxglove.Channel(
            topic.name, message_encoding='cdr',
            schema=foxglove.Schema(name=topic.type_name, encoding='ros2msg',
                                   data=topic.definition.encode()))
        self.channels[topic.name] = channel
        log, name, bridge = channel.log, topic.name, self
        if all(q['durability'] == 'transient_local' for q in topic.offered):
            latched = self.latched

            def forward_latched(data: bytes, info: dict) -> None:
                latched[name] = (data, info['received_timestamp'])
                log(data, log_time=info['received_timestamp'])
                bridge.sent += 1
            return forward_latched

        def forward(data: bytes, info: dict) -> None:
            log(data, log_time=info['received_timestamp'])
            bridge.sent += 1
        return forward

    def check(self) -> tuple[bytes, str, dict]:
        sent, self.sent = self.sent, 0
        self.sent_total += sent
        held = set(self.client_subscriptions.held)
        clients = len({client for client, _ in held})
        values = {'url': self.url, 'topics bridged': len(self.channels),
                  'clients subscribed': clients, 'channel subscriptions': len(held),
                  'messages forwarded in the period': sent,
                  'messages forwarded': self.sent_total}
        if not self.channels:
            return WARN, (f'no topic of the suite found yet under {self.get_namespace()}: '
                          'is the suite running in this namespace?'), values
        return OK, (f'{len(self.channels)} topics on {self.url}, {clients} clients on '
                    f'{len(held)} channels, {sent} messages forwarded in the period'), values

    def repeat_latched(self) -> None:
        for name, (data, stamp) in list(self.latched.items()):
            self.channels[name].log(data, log_time=stamp)

    def destroy_node(self) -> None:
        self.server.stop()
        super().destroy_node()


def main(args=None) -> int:
    return run(FoxgloveBridge, args)


if __name__ == '__main__':
    raise SystemExit(main())
