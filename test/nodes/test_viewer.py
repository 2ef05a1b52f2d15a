"""The viewer in a real browser (headless Chromium): the page on 127.0.0.1 draws the arm,
and two screenshots 0.5 s apart while the sine runs show it moving. The screenshots stay
in log/ as test output."""
import os
import subprocess
import time

import numpy as np
import pytest
from browser import Browser, chromium
from conftest import ROOT

pytestmark = pytest.mark.ros
PORT = 7123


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


def test_the_page_draws_the_arm_moving(start_node):
    if chromium() is None:
        if os.geteuid() == 0:
            pytest.fail('chromium is missing: scripts/setup.sh installs it for root')
        pytest.skip('no chromium and not root: scripts/setup.sh cannot install it')
    start_node('scara_dynamics', 'scara_container',
               arguments=['--nodes', 'reference,simulator,controller'])
    viewer = start_node('scara_dynamics', 'viewer', '-p', f'port:={PORT}')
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
        time.sleep(0.5)
        second = browser.screenshot(out / 'viewer-2.png')
    finally:
        browser.close()
    drawn = foreground(first)
    assert drawn.sum() > 500, f'{drawn.sum()} pixels off the background: the arm is not drawn'
    assert orange(first).sum() > 30, 'the upper arm\'s orange is not on the page'
    changed = np.abs(first - second).max(axis=2) > 0.1
    assert (changed & (drawn | foreground(second))).sum() > 50, (
        f'{changed.sum()} pixels changed in 0.5 s: the arm did not move')
    assert viewer.stop() == 0
    deadline = time.monotonic() + 10.0
    while listening(PORT):  # its meshcat server stops with it
        assert time.monotonic() < deadline, listening(PORT)
        time.sleep(0.2)


def test_launch_with_view_and_foxglove_prints_both_urls(tmp_path):
    result = subprocess.run([str(ROOT / 'scripts' / 'launch.sh'), '--view', '--foxglove',
                             '--duration', '8', '--log-dir', str(tmp_path)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert '[launch] the arm live: http://127.0.0.1:7000/static/' in result.stdout, (
        result.stdout)
    assert '[launch] Foxglove: open a connection to ws://127.0.0.1:8765' in result.stdout
    assert not listening(7000) and not listening(8765)  # their servers stopped with them
