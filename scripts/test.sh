#!/usr/bin/env bash
# Test the SCARA suite: set up what is missing, then pytest over test/.
#   scripts/test.sh [--quick] [PYTEST ARGS...]
# --quick runs the ROS-free tests alone (test/core: no process, no DDS; under a minute).
# Extra arguments go to pytest (e.g. scripts/test.sh -k kinematics -x); given test files or
# directories, only those run (scripts/test.sh test/nodes/test_launch.py). The files run on
# two workers where two CPUs are there (SCARA_TEST_WORKERS=N to choose).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
scara_private_domain 101 "${SCARA_TEST_DOMAIN_ID:-}"
echo "[test] ROS_DOMAIN_ID=$ROS_DOMAIN_ID RMW_IMPLEMENTATION=$RMW_IMPLEMENTATION ROS=$SCARA_ROS"
cd "$root"
if [ "${1:-}" = --quick ]; then
  shift
  exec python -m pytest test/core "$@"
fi
# The test files run on two workers (pytest-xdist, --dist loadfile: a file's tests stay
# together, each worker on a ROS domain of its own, test/conftest.py, the longest files
# first), or on one where only one CPU is there to use (taskset -c 0 scripts/test.sh).
# SCARA_TEST_WORKERS=N chooses (1: one after another).
cpus="$(nproc)"
workers="${SCARA_TEST_WORKERS:-$(( cpus < 2 ? 1 : 2 ))}"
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
