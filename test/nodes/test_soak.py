"""Load and soak of compute_ik over DDS (scara_testing.soak, the same code as
scripts/soak.sh, which runs it for 5 minutes): four clients as fast as they go with
random and malformed requests. Every answer right (valid poses solved, checked by
Pinocchio; malformed ones refused with their code and a message), none lost, the
server alive, its RSS within 10 MB."""
import os

import pytest
from scara_testing.soak import run_soak, show

pytestmark = pytest.mark.ros

SECONDS = float(os.environ.get('SCARA_SOAK_SECONDS', '10'))  # scripts/soak.sh: 300
#: before the server's RSS is first read: discovery, the first calls, the allocator settled
#: (here, after 5 s: RSS -0.4 MB over the next 10 s on 2 cores, +0.6 MB on one)
WARMUP = 5.0


def test_four_clients_random_and_malformed_requests():
    report = run_soak(SECONDS, warmup=WARMUP)
    show(report)
    assert report['server_alive'] and report['server_exit'] == 0
    assert report['wrong'] == []
    assert report['unanswered'] == 0
    assert report['valid'] > 1000 and report['malformed'] > 1000
    assert report['rss_growth_mb'] <= 10.0
