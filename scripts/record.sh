#!/usr/bin/env bash
# Record the suite's topics to a rosbag2-compatible MCAP bag (the pip runtime has no rosbag2).
#   scripts/record.sh DIR [TOPIC ...] [OPTIONS]   default topics: everything under $SCARA_NAMESPACE
#                                                 (/scara) but hidden ones, and /tf, /tf_static
#   scripts/record.sh -o DIR [TOPIC ...] [OPTIONS]
#   scripts/record.sh DIR --cell FILE [OPTIONS]  a cell of arms (config/cells/): every topic
#                                                of every arm, /tf, /tf_static, /diagnostics
#   scripts/record.sh --recover DIR               after a SIGKILL: rewrite the bag from its chunks
# The options are ros2 bag record's (scripts/record.sh --help lists them). SIGINT or SIGTERM
# finishes the bag. Full ROS 2 installs can use `ros2 bag record -s mcap`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
help=0
for arg in "$@"; do [[ "$arg" == "-h" || "$arg" == "--help" ]] && help=1; done
if [[ $help == 1 ]]; then
    sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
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
namespace="${SCARA_NAMESPACE:-/scara}"
args=()
while [[ $# -gt 0 ]]; do
    if [[ "$1" == "--cell" || "$1" == --cell=* ]]; then
        if [[ "$1" == --cell=* ]]; then cell="${1#--cell=}"; shift; else cell="${2:-}"; shift 2 || shift; fi
        # the recorder in / takes every topic of the graph: each arm's namespace and the rest
        python -c 'import sys; from scara_bringup.cell_file import CellError, load_cell
try:
    load_cell(sys.argv[1], sys.argv[2], sys.argv[3])
except CellError as error:
    print(f"scripts/record.sh: --cell {error}", file=sys.stderr)
    sys.exit(2)' "$cell" "$root/config/scara.yaml" "$root/config/arms"
        namespace=/
    else
        args+=("$1")
        shift
    fi
done
exec "$recorder" "${args[@]}" --ros-args -r "__ns:=$namespace"
