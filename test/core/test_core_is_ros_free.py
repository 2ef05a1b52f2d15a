"""The core never imports rclpy: importing every core module leaves rclpy unloaded."""
import subprocess
import sys

CORE = ['description', 'model', 'forward', 'inverse', 'jacobian', 'batch', 'dh',
        'rotations', 'checks', 'joint_state', 'pinocchio_model']
DYNAMICS_CORE = ['closed_form', 'pinocchio_dynamics', 'backends', 'urdf', 'simulator', 'profiles',
                 'control_law', 'setpoints', 'trajectory', 'rate_loop', 'conversions',
                 'mcap_bag']


def test_core_modules_do_not_import_rclpy():
    code = ('import sys\n'
            + ''.join(f'import scara_kinematics.{m}\n' for m in CORE)
            + ''.join(f'import scara_dynamics.{m}\n' for m in DYNAMICS_CORE)
            + 'print(sorted(m for m in sys.modules if m.split(".")[0] == "rclpy"))')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == '[]'
