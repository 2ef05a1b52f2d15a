#!/usr/bin/env bash
# Test the SCARA suite: set up what is missing, then pytest over test/.
#   scripts/test.sh [--quick] [PYTEST ARGS...]
# --quick runs the ROS-free tests alone (test/core: no process, no DDS; under a minute).
# Extra arguments go to pytest (e.g. scripts/test.sh -k kinematics -x); given test files or
# directories, only those run (scripts/test.sh test/nodes/test_launch.py).
# SCARA_TEST_WORKERS=N: the files on N workers (default: one per CPU, up to 4).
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
# The test files run on one pytest-xdist worker per CPU, up to 4 (--dist loadfile: a file's
# tests stay together, each worker on a ROS domain of its own, test/conftest.py, the longest
# files first); then the tests marked wall_clock (a loop's rate on the machine's clock,
# SCHED_FIFO, a stalled recorder's drops or controller's backlog) run alone, one after
# another, on an otherwise idle machine. SCARA_TEST_WORKERS=N chooses N (1: everything one
# file after another). One CPU (taskset -c 0) is one worker.
cpus="$(nproc)"
workers="${SCARA_TEST_WORKERS:-$(( cpus < 4 ? cpus : 4 ))}"
case "$workers" in
  ''|*[!0-9]*|0) echo "[test] SCARA_TEST_WORKERS=$workers: expected a whole number of workers, 1 or more" >&2; exit 2 ;;
esac
for arg in "$@"; do
  case "$arg" in -*) ;; *) if [ -e "${arg%%::*}" ]; then exec python -m pytest "$@"; fi ;; esac
done
if [ "$workers" -eq 1 ]; then
  echo "[test] 1 worker"
  exec python -m pytest test "$@"
fi
for arg in "$@"; do  # a marker expression of the caller's: one run of it, on the workers
  case "$arg" in -m|-m*) echo "[test] $workers workers"
                         exec python -m pytest test -n "$workers" --dist loadfile "$@" ;; esac
done
echo "[test] $workers workers, then the wall-clock tests alone"
status=0
python -m pytest test -n "$workers" --dist loadfile -m 'not wall_clock' "$@" || status=$?
case "$status" in 0|1|5) ;; *) exit "$status" ;; esac  # interrupted (2), or a usage error
if [ "$status" -eq 1 ]; then  # -x: stopped at the first failure, the wall-clock ones too
  for arg in "$@"; do case "$arg" in -x|--exitfirst) exit 1 ;; esac; done
fi
alone=0
python -m pytest test -m wall_clock "$@" || alone=$?
# 5 is pytest's "no test collected" (a -k that only one of the two runs matches)
if [ "$status" -eq 5 ] && [ "$alone" -eq 5 ]; then exit 5; fi
[ "$status" -eq 5 ] && status=0
[ "$alone" -eq 5 ] && alone=0
if [ "$status" -ne 0 ]; then exit "$status"; fi
exit "$alone"
