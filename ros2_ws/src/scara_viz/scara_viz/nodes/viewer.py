"""viewer: the arm live in the browser, on a Meshcat page.

    ros2 run scara_viz viewer --ros-args --params-file config/scara.yaml -r __ns:=/scara

Draws the arm from ``joint_states`` (the URDF's visuals, core.urdf), the
``reference`` pose as a translucent ghost, and a trail of the tool's path over the
last ``trail_seconds``, at most ``rate_hz`` (30) times a second. The page is
``http://<host>:<port>/static/`` (meshcat's own page, default
http://127.0.0.1:7000/static/); the viewer prints the URL. meshcat 0.3.2's own
server listens on every interface whatever it prints: this one serves meshcat's
page from a server process of the viewer's, bound to ``host`` only (127.0.0.1 by
default, a warning for anything else), and stopped with the viewer (killed, the
viewer leaves it orphaned: it sees that and exits, scara_viz.meshcat_server). Every
parameter is read-only. On /diagnostics (``viewer: scene``, each
``diagnostics.period``): the joint states received and dropped and the scene updates
drawn in the period, with the time each took (WARN when a state was dropped, or none
came), and ERROR when the page's server has exited.

A cell of arms (the container's ``--cell``: a viewer per arm, each with its arm's
description and ``base.*``): the viewers of one process on one host and port draw on one
page, the first serving it; each arm is drawn under its name, standing where
``base.parent_frame``, ``base.xyz`` and ``base.rpy`` put it in the cell's world, and the
camera frames every arm drawn.
"""
from __future__ import annotations

import subprocess
import sys
import time

import meshcat
import meshcat.geometry as g
import numpy as np
from rclpy.node import Node
from scara_description.core.urdf import urdf_text
from scara_description.robot_parameters import declare_robot
from scara_interfaces.msg import JointSetpoint
from scara_kinematics.core.forward import forward
from scara_kinematics.core.model import kinematic_model
from scara_runtime.diagnostics import ERROR, Diagnostics, InputStats
from scara_runtime.messages.checks import InputError
from scara_runtime.messages.joint_state import JointStateReader
from scara_runtime.parameters import declare, declare_host
from scara_runtime.qos import STREAM_QOS
from scara_runtime.startup import StartupError, run
from scara_runtime.throttled_log import ThrottledLog
from sensor_msgs.msg import JointState
import zmq

from ..core.arm_scene import ArmScene
from ..core.camera import base_to_world, frame_points, world_points
from ..core.parameters import VIEWER

GHOST_RGBA = [0.35, 0.6, 1.0, 0.35]
#: How long a scene update waits for the page's server (meshcat's REQ socket would wait
#: for ever on a dead one).
SERVER_TIMEOUT_MS = 1000


class Page:
    """One Meshcat page, and the arms drawn on it (their roots, placements and workspace
    points): the camera and the world's shift frame all of them."""

    def __init__(self, server, zmq_url: str, url: str) -> None:
        self.server, self.url = server, url
        self.window = meshcat.Visualizer(zmq_url=zmq_url)
        self.window.window.zmq_socket.setsockopt(zmq.RCVTIMEO, SERVER_TIMEOUT_MS)
        self.window.window.zmq_socket.setsockopt(zmq.LINGER, 0)
        self.arms: list[tuple[tuple[str, ...], np.ndarray, np.ndarray]] = []

    def add(self, roots: tuple[str, ...], placement: np.ndarray, points: np.ndarray) -> None:
        """Draw these roots at ``placement`` (4x4, their base in the world) and frame the
        page anew on every arm's ``points`` (world, (N, 3))."""
        self.arms.append((roots, placement, points))
        # framed (core.camera): Meshcat's orbit controls always look at the world's
        # origin, so the world is moved instead (the arms, their ghosts and trails, the grid
        # and the axes) to put the workspace's centre there; the camera's offset is given
        # in Meshcat's y-up camera frame, where world (x, y, z) is (x, z, -y)
        centre, (x, y, z) = frame_points(np.vstack([p for _, _, p in self.arms]))
        shift = np.eye(4)
        shift[:3, 3] = -centre
        window = self.window
        for names, at, _ in self.arms:
            for root in names:
                window[root].set_transform(shift @ at)
        for root in ('/Grid', '/Axes'):
            window[root].set_transform(shift)
        window['/Cameras/default/rotated/<object>'].set_property('position', [x, z, -y])


#: The pages this process serves, by (host, port): a cell's viewers share one.
PAGES: dict[tuple[str, int], Page] = {}


class Viewer(Node):
    """Thin adapter: joint states and setpoints in, Meshcat scene updates out."""

    def __init__(self, **options) -> None:  # options: rclpy Node's (context, ...)
        super().__init__('viewer', **options)
        self.description = declare_robot(self)
        host = declare_host(self, VIEWER['host'], 'other machines can see the arm')
        port = declare(self, VIEWER['port'])
        rate = declare(self, VIEWER['rate_hz'])
        trail = declare(self, VIEWER['trail_seconds'])
        self.log = ThrottledLog(self.get_logger())
        parent = declare(self, VIEWER['base.parent_frame'])
        xyz, rpy = declare(self, VIEWER['base.xyz']), declare(self, VIEWER['base.rpy'])
        placement = base_to_world(self.description.gravity)  # one arm: its up is z
        self.prefix = ''
        if parent:  # an arm of a cell: where the cell file puts it, drawn under its name
            from scara_description.core.description import rpy_matrix
            placement = np.eye(4)
            placement[:3, :3] = rpy_matrix(*rpy)
            placement[:3, 3] = xyz
            self.prefix = self.get_namespace().strip('/').replace('/', '_') + '/'
        self.page_key = (host, port)
        self.page = PAGES.get(self.page_key)
        self.owns_page = self.page is None
        if self.owns_page:
            self.page = Page(*self._start_server(host, port))
        self.server, self.url = self.page.server, self.page.url
        try:
            self.model = kinematic_model(self.description)
            self._load_scene(placement)
        except BaseException:  # (a stop during the start, a scene that fails): not left
            if self.owns_page:
                self._stop_server()
            raise
        if self.owns_page:
            PAGES[self.page_key] = self.page
        self.reader = JointStateReader(self.description.joint_names)
        self.q = self.reference = None
        self.trail = np.zeros((3, 0))
        self.trail_points = max(2, int(trail * rate))
        self.stats = InputStats('joint states', 'scene updates')
        self.diagnostics = Diagnostics(self)
        self.diagnostics.add('scene', self.check)
        self.create_subscription(JointState, 'joint_states', self.on_state, STREAM_QOS)
        self.create_subscription(JointSetpoint, 'reference', self.on_reference, STREAM_QOS)
        self.create_timer(1.0 / rate, self.on_timer)
        print(f'[viewer] the arm live: {self.url}', flush=True)
        self.get_logger().info(f'drawing joint_states at {rate:g} Hz on {self.url}')

    def _start_server(self, host: str, port: int):
        server = subprocess.Popen(
            [sys.executable, '-u', '-m', 'scara_viz.meshcat_server', host, str(port)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        found = {}
        deadline = time.monotonic() + 20.0
        while len(found) < 2:
            line = server.stdout.readline()
            if not line or time.monotonic() > deadline:
                server.kill()
                error = server.stderr.read().strip().splitlines()
                raise StartupError(f'the meshcat server on {host}:{port} did not start'
                                   + (f': {error[-1]}' if error else ''))
            key, _, value = line.strip().partition('=')
            if key in ('zmq_url', 'web_url'):
                found[key] = value
        return server, found['zmq_url'], found['web_url']

    def _load_scene(self, placement: np.ndarray) -> None:
        """The arm (root NAME/scara in a cell, scara alone), its ghost and its trail,
        placed in the page's world (the seed alone: its +y0 up, Meshcat's z up)."""
        urdf = urdf_text(self.description)
        window = self.page.window
        self.page_lost = ''  # why the page no longer updates, once it does not
        roots = tuple(self.prefix + name for name in ('scara', 'reference', 'trail'))
        self.arm = ArmScene(window, urdf, roots[0])
        self.ghost = ArmScene(window, urdf, roots[1], rgba=GHOST_RGBA)
        self.window = window
        self.trail_root = roots[2]
        self.page.add(roots, placement, world_points(self.model, placement))
        window['/Background'].set_property('top_color', [0.95, 0.95, 0.97])
        window['/Background'].set_property('bottom_color', [0.75, 0.77, 0.8])
        q0 = self.description.initial_positions
        self.arm.display(q0)
        self.ghost.display(q0)

    def check(self) -> tuple[bytes, str, dict]:
        level, message, values = self.stats.check()
        values['page'] = self.url
        if self._page_lost():
            return ERROR, (f'{self.page_lost}: the browser no longer sees the arm; restart '
                           'the viewer'), values
        return level, message, values

    def _page_lost(self) -> bool:
        if not self.page_lost:
            code = self.server.poll()
            if code is not None:
                self._lose_page(f'the page\'s server exited (code {code})')
        return bool(self.page_lost)

    def _lose_page(self, why: str) -> None:
        self.page_lost = why
        self.get_logger().error(f'{why}: the scene is no longer drawn; restart the viewer')

    def on_state(self, msg: JointState) -> None:
        self.stats.receive()
        try:
            self.q, _ = self.reader.read(msg.name, msg.position)
        except InputError as error:
            self.stats.drop(str(error))
            self.log.warning('drop', f'joint state dropped ({self.stats.dropped_total} so '
                             f'far): {error}')

    def on_reference(self, msg: JointSetpoint) -> None:
        try:
            self.reference = self.reader.read(msg.name, msg.position)[0]
        except InputError as error:
            self.log.warning('reference', f'reference dropped: {error}')

    def on_timer(self) -> None:
        if self._page_lost():
            return
        began = time.perf_counter_ns()
        try:
            self.draw()
        except zmq.Again:  # (killed while it drew: said as an exit, the likelier cause)
            if not self._page_lost():
                self._lose_page(f'the page\'s server did not answer in {SERVER_TIMEOUT_MS} '
                                'ms')
            return
        if self.q is not None:
            self.stats.publish(time.perf_counter_ns() - began)

    def draw(self) -> None:
        if self.q is not None:
            self.arm.display(self.q)
            tool = forward(self.model, self.q).position.reshape(3, 1)
            self.trail = np.hstack((self.trail, tool))[:, -self.trail_points:]
            if self.trail.shape[1] >= 2:
                self.window[self.trail_root].set_object(g.Line(
                    g.PointsGeometry(self.trail), g.LineBasicMaterial(color=0xd03030)))
        if self.reference is not None:
            self.ghost.display(self.reference)

    def _stop_server(self) -> None:
        self.server.terminate()
        try:
            self.server.wait(5.0)
        except subprocess.TimeoutExpired:
            self.server.kill()

    def destroy_node(self) -> None:
        if self.owns_page:
            PAGES.pop(self.page_key, None)
            self._stop_server()
        super().destroy_node()


def main(args=None) -> int:
    return run(Viewer, args)


if __name__ == '__main__':
    raise SystemExit(main())
