"""A real browser for the tests: Debian's Chromium, headless, driven over the DevTools
protocol (a WebSocket), so that two screenshots can be taken 0.5 s apart in one page.

WebGL (Meshcat's three.js) renders there with SwiftShader. Chromium is installed by
scripts/setup.sh when missing and the user is root; ``chromium()`` says why a test
cannot run otherwise.
"""
from __future__ import annotations

import base64
import io
import itertools
import json
import pathlib
import shutil
import subprocess
import tempfile
import time
import urllib.request

FLAGS = ['--headless=new', '--no-sandbox', '--enable-unsafe-swiftshader',
         '--use-angle=swiftshader', '--disable-background-networking',
         '--disable-component-update', '--disable-sync', '--disable-quic', '--no-first-run',
         '--window-size=900,700', '--remote-debugging-port=0']


def chromium() -> str | None:
    """The browser's path, or None when it is not installed."""
    return shutil.which('chromium') or shutil.which('chromium-browser')


class Browser:
    """One headless Chromium with one page; ``screenshot()`` returns an RGB float array."""

    def __init__(self, timeout: float = 30.0) -> None:
        from websockets.sync.client import connect

        self.profile = tempfile.mkdtemp(prefix='scara-chromium-')
        self.process = subprocess.Popen([chromium(), *FLAGS, f'--user-data-dir={self.profile}',
                                         'about:blank'], stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL)
        active = pathlib.Path(self.profile) / 'DevToolsActivePort'
        deadline = time.monotonic() + timeout
        while not active.exists() or len(active.read_text().split()) < 2:
            if time.monotonic() > deadline or self.process.poll() is not None:
                self.close()
                raise RuntimeError('chromium did not start its DevTools endpoint')
            time.sleep(0.1)
        port = int(active.read_text().split()[0])
        with urllib.request.urlopen(f'http://127.0.0.1:{port}/json/list', timeout=10) as answer:
            page = next(t for t in json.load(answer) if t['type'] == 'page')
        self.socket = connect(page['webSocketDebuggerUrl'], max_size=None,
                              legacy=True)  # (closed by close(), not a with block)
        self.ids = itertools.count(1)

    def call(self, method: str, **params) -> dict:
        ident = next(self.ids)
        self.socket.send(json.dumps({'id': ident, 'method': method, 'params': params}))
        while True:
            reply = json.loads(self.socket.recv(timeout=60))
            if reply.get('id') == ident:
                if 'error' in reply:
                    raise RuntimeError(f'{method}: {reply["error"]}')
                return reply.get('result', {})

    def open(self, url: str) -> None:
        self.call('Page.enable')
        self.call('Page.navigate', url=url)

    def screenshot(self, path: pathlib.Path | None = None):
        import matplotlib.image

        # right after a navigation the page may be between two renderers ("Not attached to
        # an active page", once on a loaded machine): asked again until it is there
        deadline = time.monotonic() + 30.0
        while True:
            try:
                shot = self.call('Page.captureScreenshot', format='png')
                break
            except RuntimeError as error:
                if 'Not attached to an active page' not in str(error) or (
                        time.monotonic() > deadline):
                    raise
                time.sleep(0.2)
        data = base64.b64decode(shot['data'])
        if path is not None:
            path.write_bytes(data)
        return matplotlib.image.imread(io.BytesIO(data), format='png')[:, :, :3]

    def close(self) -> None:
        socket = getattr(self, 'socket', None)
        if socket is not None:
            socket.close()
        self.process.terminate()
        try:
            self.process.wait(10)
        except subprocess.TimeoutExpired:
            self.process.kill()
        shutil.rmtree(self.profile, ignore_errors=True)
