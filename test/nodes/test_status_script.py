"""status.sh stops cleanly on SIGTERM, as on Ctrl-C: exit 0 and no traceback (rclpy's
signal handler turns SIGTERM into ExternalShutdownException)."""
import signal
import subprocess
import time

import pytest
from conftest import ROOT

pytestmark = pytest.mark.ros


def test_status_sh_stops_cleanly_on_sigterm():
    process = subprocess.Popen([str(ROOT / 'scripts' / 'status.sh')], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)  # set up, rclpy up, a screen or two (of nothing: no suite runs)
    assert process.poll() is None
    process.send_signal(signal.SIGTERM)
    out, err = process.communicate(timeout=20)
    assert process.returncode == 0, err
    assert 'Traceback' not in err, err
