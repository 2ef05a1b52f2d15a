#!/usr/bin/env bash
# Benchmarks of the SCARA suite: figures as ratios to baselines timed in the same run.
#   scripts/bench.sh [kinematics] [dynamics]     (default: all; more groups come later)
# Prints a table and writes bench/results.json.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
export ROS_DOMAIN_ID="${SCARA_BENCH_DOMAIN_ID:-$(( (RANDOM % 100) + 1 ))}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
exec python "$root/scripts/bench/run.py" "$@"
