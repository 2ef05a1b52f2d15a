"""A bare std_srvs/Trigger server: the baseline of the service round-trip benchmark."""
import rclpy
from rclpy.executors import ExternalShutdownException
from std_srvs.srv import Trigger


def main() -> None:
    rclpy.init()
    node = rclpy.create_node('bench_trigger_server', namespace='/scara')

    def answer(request, response):
        response.success = True
        return response

    node.create_service(Trigger, 'bench_trigger', answer)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
