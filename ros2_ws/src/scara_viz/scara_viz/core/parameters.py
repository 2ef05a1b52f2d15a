"""The parameters of viewer and foxglove_bridge, declared once.
No rclpy import here (scara_runtime.parameter_schema)."""
from __future__ import annotations

import dataclasses

from scara_description.core.parameters import STATE_PUBLISHER
from scara_runtime.parameter_schema import DIAGNOSTICS, NodeSchema, Parameter

#: Where the arm stands in a cell's world (state_publisher's, the same three): with
#: base.parent_frame set, the viewer draws it there instead of turning its base up.
PLACEMENT = (dataclasses.replace(STATE_PUBLISHER['base.parent_frame'], description=(
    'the cell\'s world frame the arm stands in (base.xyz, base.rpy); empty: one arm, its '
    'base turned up')), STATE_PUBLISHER['base.xyz'], STATE_PUBLISHER['base.rpy'])

VIEWER = NodeSchema('viewer', 'the Meshcat page of the arm', (
    Parameter('host', 'string', '127.0.0.1', 'address the page is served on (not loopback: a '
              'warning, other machines can see the arm)'),
    Parameter('port', 'int', 7000, 'port of the page (meshcat\'s default)', low=1, high=65535),
    Parameter('rate_hz', 'double', 30.0, 'scene updates per second, at most', unit='Hz',
              low=0.1, high=30.0),
    Parameter('trail_seconds', 'double', 3.0, 'length of the tool trail', unit='s', low=0.0,
              high=60.0),
    *PLACEMENT,
), (DIAGNOSTICS,))

#: The client capabilities the bridge advertises only when asked (foxglove.Capability names).
CAPABILITIES = {'allow_client_publish': 'ClientPublish', 'allow_parameters': 'Parameters',
                'allow_services': 'Services'}

BRIDGE = NodeSchema('foxglove_bridge', 'the Foxglove WebSocket server', (
    Parameter('host', 'string', '127.0.0.1', 'address the server listens on (not loopback: a '
              'warning, other machines can see the suite)'),
    Parameter('port', 'int', 8765, 'WebSocket port', low=1, high=65535),
    *(Parameter(name, 'bool', False, f'advertise {capability} (off: a browser tab cannot '
                'command the arm)') for name, capability in CAPABILITIES.items()),
), (DIAGNOSTICS,))
