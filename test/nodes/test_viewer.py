"""The viewer in a real browser (headless Chromium): the page on 127.0.0.1 draws the arm,
and two screenshots 0.5 s apart while the sine runs show it moving; the page's own
camera frames the workspace (its reachable tool positions, by Pinocchio here, projected
with the camera and scene matrices three.js renders with). The screenshots stay in
log/ as test output."""
import os
import signal
import subprocess
import time

import itertools
import json

import numpy as np
import pinocchio as pin
import pytest
from scara_testing.browser import Browser, chromium
from conftest import CONFIG, ROOT
from scara_description.core.description import load_description
from scara_kinematics.core.pinocchio_model import build_pinocchio_model

pytestmark = pytest.mark.ros
PORT = 7123
SIM_TIME = ('-p', 'use_sim_time:=true')
LOCKSTEP = (*SIM_TIME, '-p', 'clock.publish:=true', '-p', 'lockstep:=true')


def listening(port: int) -> list[str]:
    """The local addresses listening on ``port`` (from ss)."""
    out = subprocess.run(['ss', '-ltnH'], capture_output=True, text=True).stdout
    return [line.split()[3].rsplit(':', 1)[0] for line in out.splitlines()
            if line.split()[3].endswith(f':{port}')]


def foreground(image) -> np.ndarray:
    """Pixels that differ from the background: the background is a vertical gradient with
    grid lines across it, so each row's median colour is background there."""
    median = np.median(image, axis=1, keepdims=True)
    return np.abs(image - median).max(axis=2) > 0.15


def orange(image) -> np.ndarray:
    """Pixels of the upper arm's material (rgba 0.95 0.55 0.1, shaded)."""
    r, g, b = image[:, :, 0], image[:, :, 1], image[:, :, 2]
    return (r - b > 0.35) & (r > g) & (g > b)


#: The page's camera and the arm's root in three.js's world (column-major 4x4 matrices).
CAMERA_JS = """(() => {
  const root = viewer.scene_tree.find(['meshcat', 'scara']).object;
  root.updateMatrixWorld(true);
  viewer.camera.updateMatrixWorld(true);
  return JSON.stringify({root: root.matrixWorld.elements,
                         camera: viewer.camera.matrixWorld.elements,
                         projection: viewer.camera.projectionMatrix.elements});
})()"""


def workspace_points() -> np.ndarray:
    """The base's origin and the tool's positions (base frame, m) over a grid of the joint
    limits (b1 and b4 at their limits, 41 values of theta2 and theta3), by Pinocchio."""
    robot = load_description(str(CONFIG))
    model = build_pinocchio_model(robot)
    data = model.createData()
    tool = model.getFrameId(robot.tool_frame)
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    axes = [np.linspace(lower[k], upper[k], 2 if k in (0, 3) else 41) for k in range(4)]
    points = [np.zeros(3)]
    for q in itertools.product(*axes):
        pin.framesForwardKinematics(model, data, np.array(q))
        points.append(data.oMf[tool].translation.copy())
    return np.array(points)


def in_view(matrices: dict, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(normalized device coordinates (N, 2), depths (N,)) of base-frame ``points`` as the
    page renders them: its root's world matrix, the camera's view and projection."""
    root, camera, projection = (np.array(matrices[k]).reshape(4, 4).T
                                for k in ('root', 'camera', 'projection'))
    homogeneous = np.column_stack([points, np.ones(len(points))])
    seen = homogeneous @ (np.linalg.inv(camera) @ root).T
    clip = seen @ projection.T
    return clip[:, :2] / clip[:, 3:4], -seen[:, 2]


def test_the_page_draws_the_arm_moving(start_node):
    if chromium() is None:
        if os.geteuid() == 0:
            pytest.fail('chromium is missing: scripts/setup.sh installs it for root')
        pytest.skip('no chromium and not root: scripts/setup.sh cannot install it')
    # on simulated time in lockstep: the arm the page draws moves as the simulation
    # ticks, which a loaded machine slows but never skips
    # (stopped at the end: the next test's lockstep suite owns /clock alone)
    loop = start_node('scara_bringup', 'scara_container', *LOCKSTEP,
                      arguments=['--nodes', 'reference,simulator,controller'])
    viewer = start_node('scara_viz', 'viewer', *SIM_TIME, '-p', f'port:={PORT}')
    url = f'http://127.0.0.1:{PORT}/static/'
    deadline = time.monotonic() + 60.0
    while url not in viewer.output():
        assert time.monotonic() < deadline and viewer.alive(), viewer.output()
        time.sleep(0.2)
    assert listening(PORT) == ['127.0.0.1'], listening(PORT)  # loopback only
    browser = Browser()
    try:
        browser.open(url)
        out = ROOT / 'log'
        out.mkdir(exist_ok=True)
        deadline = time.monotonic() + 60.0
        while True:  # the page loads three.js, then the scene comes over the WebSocket
            first = browser.screenshot(out / 'viewer-1.png')
            if orange(first).sum() > 30 or time.monotonic() > deadline:
                break
            time.sleep(0.5)
        # the arm moves: a later screenshot differs where it is drawn (taken until one does,
        # 15 s at most: a loaded machine renders and updates the scene slower, not never)
        deadline = time.monotonic() + 15.0
        while True:
            time.sleep(0.5)
            second = browser.screenshot(out / 'viewer-2.png')
            changed = np.abs(first - second).max(axis=2) > 0.1
            moved = (changed & (foreground(first) | foreground(second))).sum()
            if moved > 50 or time.monotonic() > deadline:
                break
        matrices = json.loads(browser.call('Runtime.evaluate', expression=CAMERA_JS,
                                           returnByValue=True)['result']['value'])
    finally:
        browser.close()
        stopped = loop.stop()  # (here even when the test fails)
    # framed: the whole workspace in view, most of it filled, its centre in the middle
    points = workspace_points()
    ndc, depth = in_view(matrices, points)
    assert np.all(depth > 0) and np.all(np.abs(ndc) <= 1.0), np.abs(ndc).max(axis=0)
    # of 2 across the view: more than half its width and height (the framing fits a
    # window as narrow as 5:4 to 90 %: this one, 900 x 700 less the bars, is wider)
    extent = ndc.max(axis=0) - ndc.min(axis=0)
    assert np.all(extent >= 1.1), f'the workspace spans {extent / 2} of the view'
    middle = (ndc.max(axis=0) + ndc.min(axis=0)) / 2
    assert np.all(np.abs(middle) < 0.1), f'the workspace is off the middle by {middle}'
    drawn = foreground(first)
    assert drawn.sum() > 500, f'{drawn.sum()} pixels off the background: the arm is not drawn'
    assert orange(first).sum() > 30, 'the upper arm\'s orange is not on the page'
    assert moved > 50, f'{moved} pixels of the arm changed in 15 s: the arm did not move'
    assert viewer.stop() == 0 and stopped == 0
    deadline = time.monotonic() + 10.0
    while listening(PORT):  # its meshcat server stops with it
        assert time.monotonic() < deadline, listening(PORT)
        time.sleep(0.2)


def test_diagnostics_say_the_scene_is_drawn_and_a_dead_page_server_is_an_error(
        start_node, capture):
    """'viewer: scene' on /diagnostics: OK while it draws the arm (30 Hz asked: about 15
    updates in each 0.5 s period, from 1 kHz joint states); the page's server killed,
    ERROR within 3 s (simulated), and the viewer lives on."""

    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    rx = capture({'/diagnostics': DiagnosticArray}, 'viewer_diagnostics')
    # on simulated time in lockstep (with the controller lockstep needs): the viewer's
    # 30 Hz and its 0.5 s periods count the simulation's ticks, so a loaded machine
    # changes no period's counts
    loop = start_node('scara_bringup', 'scara_container', *LOCKSTEP, namespace='/viewdiag',
                      arguments=['--nodes', 'reference,simulator,controller'])
    viewer = start_node('scara_viz', 'viewer', *SIM_TIME, '-p', f'port:={PORT + 1}', '-p',
                        'diagnostics.period:=0.5', namespace='/viewdiag')
    try:
        def reports():
            return [(s, {v.key: v.value for v in s.values})
                    for _, a in rx.messages('/diagnostics') for s in a.status
                    if s.name == 'viewer: scene' and s.hardware_id == '/viewdiag']
        deadline = time.monotonic() + 60
        while sum(s.level == DiagnosticStatus.OK for s, _ in reports()) < 3:
            assert time.monotonic() < deadline and viewer.alive(), (
                [s.message for s, _ in reports()], viewer.output()[-2000:])
            time.sleep(0.2)
        drawing = [v for s, v in reports() if s.level == DiagnosticStatus.OK]
        # (a loaded viewer takes a tick's /clock late: its 0.5 s period may end a few ms of
        # simulated time late, one or two updates more; unthrottled it would be 500)
        assert max(int(v['scene updates in the period']) for v in drawing) in range(10, 21)
        # 1 kHz: ~500 a period; on one core a period of the viewer's start beside the loop
        # had 100 or fewer (the CI run of 0cbf5d2): some period has the stream's rate, every
        # one has some
        received = [int(v['joint states received in the period']) for v in drawing]
        assert max(received) > 100 and min(received) > 0, received
        assert drawing[-1]['page'] == f'http://127.0.0.1:{PORT + 1}/static/'
        server = subprocess.run(['pgrep', '-P', str(viewer.process.pid), '-f',
                                 'scara_viz.meshcat_server'],
                                capture_output=True, text=True).stdout.split()
        assert len(server) == 1, server
        seen = len(reports())
        os.kill(int(server[0]), signal.SIGKILL)
        killed = time.monotonic()
        # within 3 simulated seconds: 6 periods' reports (and a minute of wall time)
        while not any(s.level == DiagnosticStatus.ERROR for s, _ in reports()[seen:seen + 6]):
            after = [s.message for s, _ in reports()[seen:]]
            assert len(after) < 6 and time.monotonic() < killed + 60.0, after
            time.sleep(0.05)
        error = next(s for s, _ in reports()[seen:] if s.level == DiagnosticStatus.ERROR)
        assert "the page's server exited (code -9)" in error.message, error.message
        assert viewer.alive()
        assert viewer.stop() == 0 and loop.stop() == 0
    finally:  # stopped here, not at the module's end, even when the test fails: the next
        # test launches the suite, and on one core a 1 kHz loop left running would slow
        # its start past its duration
        viewer.stop()
        loop.stop()


def test_a_killed_viewer_leaves_no_page_server_behind(start_node):
    """SIGKILL gives the viewer no time to stop its page's server: the server sees it is
    orphaned and exits (a CI run's launch, stopped while the viewer was starting, once
    left one holding its port for the next test)."""

    port = PORT + 2
    viewer = start_node('scara_viz', 'viewer', '-p', f'port:={port}',
                        namespace='/viewkill')
    deadline = time.monotonic() + 60.0
    while f'http://127.0.0.1:{port}/static/' not in viewer.output():
        assert time.monotonic() < deadline and viewer.alive(), viewer.output()
        time.sleep(0.2)
    assert listening(port) == ['127.0.0.1']
    viewer.stop(signal.SIGKILL)
    deadline = time.monotonic() + 5.0  # (it looks every 0.5 s)
    while listening(port):
        assert time.monotonic() < deadline, f'port {port} still served after the viewer died'
        time.sleep(0.1)


def test_launch_with_view_and_foxglove_prints_both_urls(tmp_path):
    # stopped (SIGINT, as Ctrl-C) once both URLs are out; up to 60 s for them: on one core,
    # beside the 1 kHz loop, the viewer said its URL after 6.8 s when launched alone
    viewer = '[launch] the arm live: http://127.0.0.1:7000/static/'
    foxglove = '[launch] Foxglove: open a connection to ws://127.0.0.1:8765'
    out = tmp_path / 'launch.out'
    with open(out, 'w') as log:
        launch = subprocess.Popen([str(ROOT / 'scripts' / 'launch.sh'), '--view', '--foxglove',
                                   '--log-dir', str(tmp_path / 'logs')],
                                  stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60.0
        while not (viewer in out.read_text() and foxglove in out.read_text()):
            assert launch.poll() is None and time.monotonic() < deadline, out.read_text()
            time.sleep(0.2)
        launch.send_signal(signal.SIGINT)
        assert launch.wait(60) == 0, out.read_text()
    finally:
        if launch.poll() is None:
            launch.kill()
            launch.wait()
    assert not listening(7000) and not listening(8765)  # their servers stopped with them
