#!/usr/bin/env bash
# Run the SCARA suite from config/scara.yaml in /scara: simulator (dynamic), reference
# generator (sine), computed-torque controller, Jacobian publisher, kinematics and
# dynamics servers. Sets up what is missing first. `scripts/launch.sh --help` for options
# (--params-file, --namespace, --mode, --profile, --record, --black-box, --duration,
# --log-dir, --deployment, --nodes, --view, --foxglove, --sim-time, --lockstep, ...;
# --replay BAG [--rate R] [--loop] plays a bag instead of simulating; every option:
# docs/command-line.md). Ctrl-C or SIGTERM stops everything it started; exit 0 when all
# stopped cleanly, 1 if a node died (it says which). On a full ROS 2 install:
#   ros2 launch scara_bringup scara.launch.py
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
case " $* " in
    *" -h "*|*" --help "*) ;;
    *) "$root/scripts/setup.sh" >&2 ;;
esac
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
exec python "$root/scripts/launch.py" "$@"
