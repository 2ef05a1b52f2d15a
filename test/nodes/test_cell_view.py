"""Seeing a cell (issue 37, part 3): ``launch.sh --cell config/cells/two_arms.yaml --view
--foxglove``, in lockstep. In a real browser (headless Chromium) the one page draws both
arms, each where the cell file puts it: the two arms' roots in three.js's world are
apart by the cell file's placements, and the page's camera has both arms' workspaces in
view (their tool positions over the joint limits, by Pinocchio here); the arms move. The
one Foxglove bridge advertises both arms' topics and the one tf tree."""
import json
import os
import subprocess
import time

import itertools
import numpy as np
import pinocchio as pin
import pytest
import yaml
from conftest import CONFIG, ROOT
from scara_description.arms import arm_file
from scara_description.core.description import load_description, rpy_matrix
from scara_kinematics.core.pinocchio_model import build_pinocchio_model
from scara_testing.browser import Browser, chromium

pytestmark = pytest.mark.ros
CELL = ROOT / 'config' / 'cells' / 'two_arms.yaml'
VIEW_PORT, BRIDGE_PORT = 7131, 8791
#: Each arm's root and the page's camera in three.js's world (column-major 4x4).
ROOTS_JS = """(() => {
  const found = {};
  for (const arm of ['seed', 'cobra']) {
    const node = viewer.scene_tree.find(['meshcat', arm, 'scara']).object;
    node.updateMatrixWorld(true);
    found[arm] = node.matrixWorld.elements;
  }
  viewer.camera.updateMatrixWorld(true);
  found.camera = viewer.camera.matrixWorld.elements;
  found.projection = viewer.camera.projectionMatrix.elements;
  found.children = viewer.scene_tree.find(['meshcat', 'cobra', 'scara']).object.children.length;
  return JSON.stringify(found);
})()"""


def orange(image) -> np.ndarray:
    r, g, b = image[:, :, 0], image[:, :, 1], image[:, :, 2]
    return (r - b > 0.35) & (r > g) & (g > b)


def tool_positions(robot) -> np.ndarray:
    """The base's origin and the tool's positions (base frame) over a grid of the joint
    limits (a prismatic joint at both limits, 13 values of each revolute one), by
    Pinocchio."""
    model = build_pinocchio_model(robot)
    data = model.createData()
    tool = model.getFrameId(robot.tool_frame)
    axes = [np.linspace(robot.lower[k], robot.upper[k], 13 if robot.is_revolute[k] else 2)
            for k in range(4)]
    points = [np.zeros(3)]
    for q in itertools.product(*axes):
        pin.framesForwardKinematics(model, data, np.array(q))
        points.append(data.oMf[tool].translation.copy())
    return np.array(points)


def placement(entry) -> np.ndarray:
    at = np.eye(4)
    at[:3, :3] = rpy_matrix(*entry['base']['rpy'])
    at[:3, 3] = entry['base']['xyz']
    return at


def test_the_page_draws_every_arm_where_the_cell_puts_it_and_foxglove_serves_them(tmp_path):
    if chromium() is None:
        if os.geteuid() == 0:
            pytest.fail('chromium is missing: scripts/setup.sh installs it for root')
        pytest.skip('no chromium and not root: scripts/setup.sh cannot install it')
    ports = tmp_path / 'ports.yaml'
    ports.write_text(yaml.safe_dump({
        '/**/viewer': {'ros__parameters': {'port': VIEW_PORT}},
        '/**/foxglove_bridge': {'ros__parameters': {'port': BRIDGE_PORT}}}))
    logs = tmp_path / 'logs'
    launch = subprocess.Popen(
        [str(ROOT / 'scripts' / 'launch.sh'), '--cell', str(CELL), '--view', '--foxglove',
         '--lockstep', '--params-file', str(ports), '--duration', '300', '--log-dir',
         str(logs)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    url = f'http://127.0.0.1:{VIEW_PORT}/static/'
    browser = None
    try:
        log = logs / 'scara_container.log'
        deadline = time.monotonic() + 90.0
        while not log.exists() or log.read_text().count(f'[viewer] the arm live: {url}') < 2:
            assert time.monotonic() < deadline and launch.poll() is None
            time.sleep(0.2)
        channels = advertised(time.monotonic() + 60.0)
        browser = Browser()
        browser.open(url)
        deadline = time.monotonic() + 60.0
        while True:  # three.js loads, then the scene comes over the WebSocket
            try:
                found = json.loads(browser.call('Runtime.evaluate', expression=ROOTS_JS,
                                                returnByValue=True)['result']['value'])
                if found['children']:
                    break
            except (KeyError, TypeError):
                pass
            assert time.monotonic() < deadline, 'the page never drew both arms'
            time.sleep(0.5)
        (ROOT / 'log').mkdir(exist_ok=True)
        first = browser.screenshot(ROOT / 'log' / 'cell-view-1.png')
        deadline = time.monotonic() + 30.0
        while True:  # the arms move (lockstep: as the simulation ticks)
            time.sleep(0.5)
            second = browser.screenshot(ROOT / 'log' / 'cell-view-2.png')
            moved = int((np.abs(first - second).max(axis=2) > 0.1).sum())
            if moved > 100 or time.monotonic() > deadline:
                break
        deadline = time.monotonic() + 30.0
        while True:  # once the page's orbit controls have turned the camera to the origin
            found = json.loads(browser.call('Runtime.evaluate', expression=ROOTS_JS,
                                            returnByValue=True)['result']['value'])
            camera = np.array(found['camera']).reshape(4, 4).T
            looks = -camera[:3, 2] @ -camera[:3, 3] / np.linalg.norm(camera[:3, 3])
            if looks > 1.0 - 1e-9 or time.monotonic() > deadline:
                break
            time.sleep(0.5)
    finally:
        if browser is not None:
            browser.close()
        launch.send_signal(2)
        output = launch.communicate(timeout=90)[0]
    assert launch.returncode == 0, output
    assert {'/seed/joint_states', '/cobra/joint_states', '/seed/robot_description',
            '/cobra/robot_description', '/tf', '/tf_static'} <= channels, sorted(channels)
    assert moved > 100, f'{moved} pixels changed in 30 s: the arms did not move'
    assert orange(first).sum() > 30
    cell = {entry['name']: entry for entry in yaml.safe_load(CELL.read_text())['cell']['arms']}
    roots = {arm: np.array(found[arm]).reshape(4, 4).T for arm in cell}
    # the page's world is the cell's, shifted: the arms stand apart as the file says
    np.testing.assert_allclose(np.linalg.inv(roots['seed']) @ roots['cobra'],
                               np.linalg.inv(placement(cell['seed'])) @ placement(cell['cobra']),
                               atol=1e-6)
    camera, projection = (np.array(found[k]).reshape(4, 4).T for k in ('camera', 'projection'))
    for arm, entry in cell.items():
        robot = load_description(str(CONFIG), arm_file(entry['arm'], ROOT / 'config' / 'arms'))
        points = tool_positions(robot)
        seen = np.column_stack([points, np.ones(len(points))]) @ (
            np.linalg.inv(camera) @ roots[arm]).T
        clip = seen @ projection.T
        ndc = clip[:, :2] / clip[:, 3:4]
        assert np.all(-seen[:, 2] > 0) and np.all(np.abs(ndc) <= 1.0), (
            arm, np.abs(ndc).max(axis=0))


def advertised(deadline: float) -> set:
    """The topics the cell's one Foxglove bridge advertises to a client."""
    from websockets.sync.client import connect

    while True:
        try:
            socket = connect(f'ws://127.0.0.1:{BRIDGE_PORT}', open_timeout=5, close_timeout=2,
                             subprotocols=['foxglove.sdk.v1', 'foxglove.websocket.v1'],
                             max_size=None, legacy=True)  # (closed below)
            break
        except OSError:
            assert time.monotonic() < deadline, 'no Foxglove server'
            time.sleep(0.5)
    topics: set = set()
    try:
        while not {'/seed/joint_states', '/cobra/joint_states'} <= topics:
            assert time.monotonic() < deadline, sorted(topics)
            message = json.loads(socket.recv(timeout=30))
            if message['op'] == 'advertise':
                topics |= {c['topic'] for c in message['channels']}
        end = time.monotonic() + 2.0  # the rest of the first advertisements
        while time.monotonic() < end:
            try:
                message = json.loads(socket.recv(timeout=0.5))
            except TimeoutError:
                continue
            if message['op'] == 'advertise':
                topics |= {c['topic'] for c in message['channels']}
    finally:
        socket.close()
    return topics
