#!/usr/bin/env bash
# Record the suite's topics to a rosbag2-compatible MCAP bag (the pip runtime has no rosbag2).
#   scripts/record.sh DIR [TOPIC ...] [OPTIONS]   default topics: everything under $SCARA_NAMESPACE
#                                                 (/scara) but hidden ones, and /tf, /tf_static
#   scripts/record.sh -o DIR [TOPIC ...] [OPTIONS]
#   scripts/record.sh --recover DIR               after a SIGKILL: rewrite the bag from its chunks
# The options are ros2 bag record's (scripts/record.sh --help lists them). SIGINT or SIGTERM
# finishes the bag. Full ROS 2 installs can use `ros2 bag record -s mcap`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
help=0
for arg in "$@"; do [[ "$arg" == "-h" || "$arg" == "--help" ]] && help=1; done
if [[ $help == 1 ]]; then
    sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'
    echo
    "$root/scripts/setup.sh" >/dev/null
    # shellcheck disable=SC1091
    . "$root/scripts/env.sh"
    exec "$root/ros2_ws/install/scara_runtime/lib/scara_runtime/bag_recorder" --help
fi
if [[ $# -lt 1 ]]; then
    echo "scripts/record.sh: expected DIR [TOPIC ...], -o DIR [TOPIC ...] or --recover DIR (see scripts/record.sh --help)" >&2
    exit 2
fi
"$root/scripts/setup.sh" >&2
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
recorder="$root/ros2_ws/install/scara_runtime/lib/scara_runtime/bag_recorder"
if [[ "$1" == "--recover" ]]; then
    exec "$recorder" "$@"
fi
exec "$recorder" "$@" --ros-args -r "__ns:=${SCARA_NAMESPACE:-/scara}"
