#!/usr/bin/env bash
# Test the SCARA suite: set up what is missing, then pytest over test/.
#   scripts/test.sh [--quick] [PYTEST ARGS...]
# --quick runs the ROS-free tests alone (test/core: no process, no DDS; under a minute).
# Extra arguments go to pytest (e.g. scripts/test.sh -k kinematics -x); given test files or
# directories, only those run (scripts/test.sh test/nodes/test_launch.py).
# SCARA_TEST_WORKERS=N: the files on N workers.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
scara_private_domain 101 "${SCARA_TEST_DOMAIN_ID:-}"
echo "[test] ROS_DOMAIN_ID=$ROS_DOMAIN_ID RMW_IMPLEMENTATION=$RMW_IMPLEMENTATION ROS=$SCARA_ROS"
cd "$root"
if [ "${1:-}" = --quick ]; then
  # ROS-free tests share nothing (no domain, no port): one worker per free CPU, up to 4
  shift
  cpus="$(nproc)"
  quick=()
  [ "$cpus" -gt 1 ] && quick=(-n "$(( cpus < 4 ? cpus : 4 ))")
  exec python -m pytest test/core "${quick[@]}" "$@"
fi
# The test files run one after another. SCARA_TEST_WORKERS=N runs them on N pytest-xdist
# workers (--dist loadfile: a file's tests stay together, each worker on a ROS domain of
# its own, test/conftest.py, the longest files first). Not the default: on two cores two
# workers saturate both (11 min instead of 12 here), and the tests of wall-clock behaviour
# (a loop's rate, a throttled process, a stalled recorder) then fail beside another file.
workers="${SCARA_TEST_WORKERS:-1}"
case "$workers" in
  ''|*[!0-9]*|0) echo "[test] SCARA_TEST_WORKERS=$workers: expected a whole number of workers, 1 or more" >&2; exit 2 ;;
esac
parallel=()
[ "$workers" -gt 1 ] && parallel=(-n "$workers" --dist loadfile)
for arg in "$@"; do
  case "$arg" in -*) ;; *) if [ -e "${arg%%::*}" ]; then exec python -m pytest "$@"; fi ;; esac
done
echo "[test] $workers worker(s)"
exec python -m pytest test "${parallel[@]}" "$@"
