#!/usr/bin/env bash
# The seed's Part 6, as a report: runs the kinematic-mode experiment (the effort F1, tau2,
# tau3, F4 the sine motion needs) and the closed loop, records both to MCAP bags, and
# writes to OUTDIR the plots (efforts from the simulator, the closed-form model and
# Pinocchio; tracking error) and summary.md. Exit 0 when the models agree and tracking
# meets 1e-3 RMS.   scripts/verify.sh OUTDIR    (SCARA_VERIFY_SECONDS per run, default 8)
#   [--sim-time] [--real-time-factor R|max] [--lockstep]: as scripts/launch.sh's (the
#   seconds are then simulated; the kinematic run has no controller to lockstep with).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh" >&2
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
exec python "$root/scripts/verify.py" "$@"
