#!/usr/bin/env bash
# Benchmarks of the SCARA suite: figures as ratios to baselines timed in the same run.
#   scripts/bench.sh [kinematics] [dynamics] [services] [loop] [record] [action] [see]
#                    [identify] [stack] [time] [hosts] [play] [load] [arms] [cell]
#                    (default: all)
#                    [--sim-time] [--real-time-factor R|max] [--lockstep]  (launch.sh's, for
#                    identify's records)
# The long groups: identify records two 60 s bags, stack runs the whole suite 60 s; the
# loop runs 60 s per deployment (SCARA_BENCH_LOOP_SECONDS=10 shortens it,
# SCARA_BENCH_STACK_SECONDS the stack; time runs its lockstep cases over
# SCARA_BENCH_TIME_SECONDS simulated seconds, 30 by default, and real time over twice that;
# hosts runs the loop split over two network namespaces (root) and on one host, 60 s each,
# SCARA_BENCH_HOSTS_SECONDS); play plays a 60 s bag of five 1 kHz topics at rates 1 and 5
# (SCARA_BENCH_PLAY_SECONDS); load runs the stall probes alone, then the loop in each
# deployment beside 0, 1 and 2 busy processes, 60 s each (SCARA_BENCH_LOAD_SECONDS), the
# container loop stopped 30-400 ms, and the cost of /diagnostics; arms compares the
# generated model with the hand-derived one, the Cobra 600's loop with the seed's (20 s
# each, SCARA_BENCH_ARMS_SECONDS) and the start of a new arm, cold and cached; cell runs
# 1, 2, 4 and 8 seed arms in one container, 20 s each on the wall clock and 10 s in
# lockstep, in two rounds (SCARA_BENCH_CELL_ROUNDS; medians), then one arm's loop with and
# without the in-process rule (20 s each; SCARA_BENCH_CELL_SECONDS).
# scripts/soak.sh is the load and soak run.
# Prints a table and writes bench/results.json.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
scara_private_domain 1 "${SCARA_BENCH_DOMAIN_ID:-}"
exec python "$root/scripts/bench/run.py" "$@"
