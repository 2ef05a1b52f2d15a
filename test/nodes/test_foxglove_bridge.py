"""The Foxglove bridge with a client that speaks the Foxglove WebSocket protocol: every topic
arrives as CDR that decodes, the 1 kHz topics lose nothing over 5 s (simulated, in
lockstep), the URDF is served as an asset, and a client's attempt to publish is refused."""
import importlib
import json
import struct
import time

import pytest
from rclpy.serialization import deserialize_message
from scara_testing.ros import stamp_of

PORT = 8799
pytestmark = pytest.mark.ros


def get_message(type_name: str):
    package, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


TOPICS = ['/scara/joint_states', '/scara/reference', '/scara/effort_command',
          '/scara/controller_state', '/scara/robot_description', '/tf', '/tf_static',
          '/diagnostics']


def connect_client(deadline: float):
    from websockets.sync.client import connect

    while True:  # the server starts with the container
        try:
            return connect(f'ws://127.0.0.1:{PORT}', open_timeout=5, close_timeout=2,
                           subprotocols=['foxglove.sdk.v1', 'foxglove.websocket.v1'],
                           max_size=None, legacy=True)  # (closed by the caller)
        except OSError:
            assert time.monotonic() < deadline, 'no Foxglove server'
            time.sleep(0.5)


@pytest.fixture(scope='module')
def server(start_node):
    # on simulated time in lockstep: the 1 kHz streams are counted in simulated ticks,
    # which a loaded machine slows but never skips
    container = start_node('scara_bringup', 'scara_container', '-p', f'port:={PORT}',
                           '-p', 'use_sim_time:=true', '-p', 'clock.publish:=true',
                           '-p', 'lockstep:=true',
                           arguments=['--nodes', 'reference,simulator,controller,state,foxglove'])
    connect_client(time.monotonic() + 60.0).close()
    return container


@pytest.fixture
def client(server):
    """A connection of the test's own: a stream one test subscribed to and left in the
    server's send buffer cannot hold up the next (on one core the 1 kHz backlog took over
    20 s to drain, and the client's keepalive ping waited behind it)."""
    socket = connect_client(time.monotonic() + 10.0)
    yield socket
    socket.close()


def test_every_topic_arrives_as_cdr_and_the_1_khz_topics_lose_nothing(server, client, capture):
    from scara_interfaces.msg import ControllerState, JointSetpoint
    from sensor_msgs.msg import JointState

    # the same 1 kHz topics straight from DDS: what the bridge had to forward
    direct = capture({'/scara/joint_states': JointState, '/scara/reference': JointSetpoint,
                      '/scara/controller_state': ControllerState}, 'direct')
    info, channels = None, {}
    deadline = time.monotonic() + 30.0
    while info is None or not set(TOPICS) <= {c['topic'] for c in channels.values()}:
        assert time.monotonic() < deadline, sorted(c['topic'] for c in channels.values())
        message = json.loads(client.recv(timeout=30))
        if message['op'] == 'serverInfo':
            info = message
        elif message['op'] == 'advertise':
            channels.update({c['id']: c for c in message['channels']})
    # security: nothing a tab could use to command the arm is advertised
    assert not {'clientPublish', 'parameters', 'parametersSubscribe', 'services'} & set(
        info.get('capabilities', []))
    wanted = [c for c in channels.values() if c['topic'] in TOPICS]
    assert all(c['encoding'] == 'cdr' and c['schemaEncoding'] == 'ros2msg' for c in wanted)
    # a moment before subscribing: a one-core run that subscribed at once to the channel
    # advertised last (/tf_static) was refused by foxglove-sdk's server ("attempted to
    # subscribe to unknown channel", logged while the bridge was still making it) and never
    # had it
    time.sleep(0.5)
    client.send(json.dumps({'op': 'subscribe', 'subscriptions': [
        {'id': k, 'channelId': c['id']} for k, c in enumerate(wanted)]}))
    received = {c['topic']: [] for c in wanted}
    states = received['/scara/joint_states']
    start = time.monotonic()
    try:  # 5 simulated seconds of joint states (counted; a minute of wall time at most)
        while len(states) < 5_000:
            assert time.monotonic() - start < 60.0, f'{len(states)} joint states in 60 s'
            frame = client.recv(timeout=10)
            if isinstance(frame, bytes) and frame[0] == 0x01:  # message data
                subscription, = struct.unpack_from('<I', frame, 1)
                received[wanted[subscription]['topic']].append(frame[13:])
        elapsed = time.monotonic() - start
    finally:
        client.send(json.dumps({'op': 'unsubscribe',
                                'subscriptionIds': list(range(len(wanted)))}))
    types = {c['topic']: get_message(c['schemaName']) for c in wanted}
    decoded = {topic: [deserialize_message(data, types[topic]) for data in frames]
               for topic, frames in received.items()}
    missing = [t for t in TOPICS if not decoded[t]]
    assert not missing, f'nothing on {missing} in 5 simulated s; ' + ', '.join(
        f'{t} {len(v)}' for t, v in decoded.items()) + '; the bridge said: ' + ' | '.join(
        line for line in server.output().splitlines() if any(t in line for t in missing))
    assert 'joint4' in decoded['/scara/robot_description'][0].data
    for topic in ('/scara/joint_states', '/scara/controller_state', '/scara/reference'):
        stamps = [m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec for m in decoded[topic]]
        assert len(stamps) > 4500, (topic, len(stamps))  # 5 simulated s at 1 kHz
        # every message DDS carried between the client's first and last is at the client
        # (a stall of the simulator would gap both alike: the source, not the bridge)
        seen = {stamp_of(m) for _, m in direct.messages(topic)}
        at_client = set(stamps)
        lost = [t for t in seen if min(stamps) <= t <= max(stamps) and t not in at_client]
        assert not lost, (topic, len(lost), len(stamps))
    # (effort_command has no stamp to match: counted, less the skew of its subscription's
    # start and end against joint_states' in the bridge, tens of ms at 1 kHz when loaded)
    assert len(decoded['/scara/effort_command']) >= len(decoded['/scara/joint_states']) - 50
    # the bridge's own status, through itself: this client on every channel it took, and
    # at least as many messages forwarded each second as the client received
    reports = [{v.key: v.value for v in s.values} for a in decoded['/diagnostics']
               for s in a.status if s.name == 'foxglove_bridge: server']
    assert reports, [s.name for a in decoded['/diagnostics'] for s in a.status]
    assert int(reports[-1]['topics bridged']) >= len(TOPICS)
    assert (int(reports[-1]['clients subscribed']), int(reports[-1]['channel subscriptions'])) \
        == (1, len(wanted))
    # (the bridge's periods are of the steady clock: so is this rate)
    per_second = sum(len(frames) for frames in received.values()) / elapsed
    assert max(int(r['messages forwarded in the period']) for r in reports) >= 0.9 * per_second


def test_the_urdf_is_served_as_an_asset(client):
    client.send(json.dumps({'op': 'fetchAsset', 'uri': 'package://scara_description/urdf/'
                            'scara.urdf', 'requestId': 7}))
    deadline = time.monotonic() + 10.0
    while True:
        assert time.monotonic() < deadline, 'no fetchAsset response'
        frame = client.recv(timeout=10)
        if isinstance(frame, bytes) and frame[0] == 0x04:  # fetch asset response
            request, status = struct.unpack_from('<IB', frame, 1)
            assert request == 7 and status == 0
            length, = struct.unpack_from('<I', frame, 6)
            assert b'<robot name="scara">' in frame[10 + length:]
            break


def test_a_client_cannot_publish(client):
    client.send(json.dumps({'op': 'advertise', 'channels': [
        {'id': 1, 'topic': '/scara/effort_command', 'encoding': 'cdr',
         'schemaName': 'std_msgs/msg/Float64MultiArray'}]}))
    deadline = time.monotonic() + 10.0
    while True:
        assert time.monotonic() < deadline, 'the advertise was not answered'
        frame = client.recv(timeout=10)
        if isinstance(frame, str):
            message = json.loads(frame)
            if message['op'] == 'status':
                assert message['level'] == 2, message  # an error: refused
                break


def test_the_shipped_layout_names_what_the_suite_publishes():
    from conftest import ROOT

    layout = json.loads((ROOT / 'config' / 'foxglove_layout.json').read_text())
    panels = layout['configById']
    urdf, = panels['3D!scara']['layers'].values()
    assert (urdf['layerId'], urdf['topic']) == ('foxglove.Urdf', '/scara/robot_description')
    fields = {'/scara/controller_state': get_message('scara_interfaces/msg/ControllerState'),
              '/scara/effort_command': get_message('std_msgs/msg/Float64MultiArray')}
    # the health panel reads /diagnostics, which the bridge forwards (TOPICS)
    assert panels['DiagnosticSummary!health']['topicToRender'] == '/diagnostics'
    for name in ('Plot!tracking', 'Plot!efforts'):
        for path in panels[name]['paths']:
            topic, field = path['value'].split('.', 1)
            assert hasattr(fields[topic](), field.split('[')[0]), path['value']

    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node['first']) + leaves(
            node['second'])
    assert sorted(leaves(layout['layout'])) == sorted(panels)
