#!/usr/bin/env bash
# Call the suite's services from the shell (the pip runtime has no `ros2` CLI).
#   scripts/call.sh fk 0.08 0.3 0.2 0.05
#   scripts/call.sh ik 0.6 -0.3 0.3 0.5 [--seed 0.08 0.3 0.2 0.05] [--ignore-limits]
#   scripts/call.sh jacobian 0.08 0.3 0.2 0.05
#   scripts/call.sh trajectory --point 1 0.1 0.3 -0.2 0.05 --point 2 0.2 0.5 -0.5 0.1
#       (a follow_joint_trajectory goal; prints its feedback; Ctrl-C cancels it)
#   scripts/call.sh player pause|resume|toggle|is-paused|next|get-rate|rate R|seek T
#       (a bag_player's controls, rosbag2's services; --node NAME for another player)
#   scripts/call.sh lifecycle NODE [get|configure|activate|deactivate|cleanup|shutdown]
#       (a managed node's state, or a transition, then its state: e.g.
#       computed_torque_controller; a transition the node refuses exits 1)
# Exits 0 on success (a goal: SUCCESSFUL), 1 when the service answers success = false
# (a goal ends otherwise), 2 on bad usage, 3 when the service or action is not there.
# scripts/call.sh --help for the options.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
exec python "$root/scripts/call.py" "$@"
