"""The viewer's page server: meshcat's ZMQ/web bridge, in a process of its own.

``python -m scara_viz.meshcat_server HOST PORT`` prints ``zmq_url=...`` and
``web_url=...``, then serves until the viewer that started it is gone. It imports
meshcat's server alone, not the viewer (rclpy, Pinocchio's visualizers): a start costs
about 0.4 s of CPU instead of 2.
"""
from __future__ import annotations

import os
import sys
import threading
import time

#: How often (s) the page's server looks whether its viewer is still there.
ORPHAN_POLL_S = 0.5


def serve(host: str, port: int) -> None:
    """Run meshcat's bridge with its web server bound to ``host`` only (meshcat 0.3.2
    listens on every interface), until the viewer that started it is gone (killed, or
    stopped before it could stop this)."""
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    parent = os.getppid()

    def orphaned() -> None:  # an orphan is adopted by another process: its parent changes
        while os.getppid() == parent:
            time.sleep(ORPHAN_POLL_S)
        os._exit(0)
    threading.Thread(target=orphaned, daemon=True).start()

    class LoopbackBridge(ZMQWebSocketBridge):
        def make_app(self):
            app = super().make_app()
            listen = app.listen
            app.listen = lambda p, **kw: listen(p, address=self.host, **kw)
            return app

    bridge = LoopbackBridge(host=host, port=port)
    print(f'zmq_url={bridge.zmq_url}', flush=True)
    print(f'web_url={bridge.web_url}', flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


def main(argv: list[str]) -> int:
    if len(argv) != 3 or not argv[2].isdigit():
        print('usage: python -m scara_viz.meshcat_server HOST PORT', file=sys.stderr)
        return 2
    serve(argv[1], int(argv[2]))
    return 0


if __name__ == '__main__':
    raise SystemExit(main(sys.argv))
