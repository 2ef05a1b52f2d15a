#!/usr/bin/env bash
# The suite's health, one screen refreshed every second, from /diagnostics (every status:
# level, '<node>: <task>', message; worst first; STALE when silent for three periods).
#   scripts/status.sh [--period S] [--once]
# --once: the first screen (after the first report and one period), then exit 0 (all
# OK), 1 (a WARN, ERROR or STALE) or 3 (nothing heard in 10 s). On a full ROS 2 install
# rqt_robot_monitor reads the same topic.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
exec python "$root/scripts/status.py" "$@"
