"""A service callback that raises is answered (success = false, the error in message) and
logged once, throttled; the node lives on. Over DDS, against a real process on the suite's
runtime: one service made with runtime.services.serve, one plain rclpy service that the
StreamExecutor answers itself."""
import subprocess
import sys

import pytest
from scara_testing.ros import service_client
from scara_runtime.services import call
from std_srvs.srv import Trigger

pytestmark = pytest.mark.ros

SERVER = '''
from rclpy.node import Node
from std_srvs.srv import Trigger
from scara_runtime.services import serve
from scara_runtime.startup import run


def fail(request, response):
    return 1 / 0


class Failing(Node):
    def __init__(self):
        super().__init__('failing_server', namespace='/service_errors')
        serve(self, Trigger, 'served', fail)
        self.create_service(Trigger, 'plain', fail)


raise SystemExit(run(Failing))
'''


@pytest.fixture(scope='module')
def server(tmp_path_factory):
    log = tmp_path_factory.mktemp('service-errors') / 'server.log'
    with open(log, 'w+b') as out:
        process = subprocess.Popen([sys.executable, '-c', SERVER], stdout=out,
                                   stderr=subprocess.STDOUT)
        yield process, log
        process.terminate()
        assert process.wait(10) == 0, log.read_text()


@pytest.mark.parametrize('name', ['served', 'plain'])
def test_a_failing_callback_is_answered_and_logged_once(server, ros_client, name):
    process, log = server
    client = service_client(ros_client, Trigger, f'/service_errors/{name}')
    for _ in range(5):
        response = call(ros_client[1], client, Trigger.Request(), timeout=5.0)
        assert not response.success
        assert response.message == 'internal error: ZeroDivisionError: division by zero'
    assert process.poll() is None
    text = log.read_text()
    # six failures (service_client's probe, then five), a traceback at most every 2 s
    # (throttled): one here, as the calls take milliseconds; fewer than five even on a
    # machine that stalls between them
    logged = text.count(f'[service_errors.failing_server]: {name} failed:')
    assert 1 <= logged < 5, text
    assert 'ZeroDivisionError' in text
