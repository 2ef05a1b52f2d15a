#!/usr/bin/env bash
# The arm live in the browser, beside a running suite: starts the viewer node (Pinocchio's
# Meshcat visualizer: the arm from joint_states, the reference as a ghost, the tool's trail)
# and prints its URL (default http://127.0.0.1:7000/static/, loopback only). Ctrl-C stops it
# and its page server. More ROS arguments follow, e.g.  scripts/view.sh -p port:=7001
# (scripts/launch.sh --view starts it in the suite's container instead).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ $# -ge 1 && ( "$1" == "-h" || "$1" == "--help" ) ]]; then
    sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'
    exit 0
fi
"$root/scripts/setup.sh" >&2
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
exec "$root/ros2_ws/install/scara_viz/lib/scara_viz/viewer" --ros-args \
    --params-file "$root/config/scara.yaml" -r "__ns:=${SCARA_NAMESPACE:-/scara}" "$@"
