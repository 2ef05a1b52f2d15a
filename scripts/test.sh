#!/usr/bin/env bash
# Test the SCARA suite: set up what is missing, then pytest over test/.
# Extra arguments go to pytest (e.g. scripts/test.sh -k kinematics -x).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
# A domain of its own for every run, on loopback only, so parallel runs never meet.
export ROS_DOMAIN_ID="${SCARA_TEST_DOMAIN_ID:-$(( (RANDOM % 100) + 101 ))}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
unset ROS_LOCALHOST_ONLY
echo "[test] ROS_DOMAIN_ID=$ROS_DOMAIN_ID RMW_IMPLEMENTATION=$RMW_IMPLEMENTATION ROS=$SCARA_ROS"
cd "$root"
exec python -m pytest test "$@"
