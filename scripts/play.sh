#!/usr/bin/env bash
# Play a bag back on the graph (the pip runtime has no rosbag2; full installs have
# `ros2 bag play`, whose options these are):
#   scripts/play.sh BAG [--rate R] [--loop] [--delay S] [--clock [HZ]] [--topics T ...]
#                   [--exclude-topics T ...] [--regex RE] [--exclude-regex RE]
#                   [--start-offset S] [--playback-duration S] [--start-paused]
#                   [--remap FROM:=TO ...] [--qos-profile-overrides-path FILE]
#                   [--wait-for-subscribers S] [--disable-keyboard-controls]
# Keys in a terminal: space pause/resume, right arrow next message, up/down rate +/-10 %.
# BAG: a bag directory (the suite's, ros2 bag record -s mcap's, rosbags') or a .mcap file.
# Ends when the bag has played (never with --loop); SIGINT or SIGTERM stops it.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
case " $* " in
    *" -h "*|*" --help "*) ;;
    *) "$root/scripts/setup.sh" >&2 ;;
esac
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
exec "$root/ros2_ws/install/scara_runtime/lib/scara_runtime/bag_player" "$@" \
    --ros-args -r "__ns:=${SCARA_NAMESPACE:-/scara}"
