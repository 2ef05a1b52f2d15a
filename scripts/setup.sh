#!/usr/bin/env bash
# Set up the SCARA suite from nothing; a second run with nothing changed takes seconds.
#   1. .venv/ with the pinned requirements (and the ROS 2 Jazzy wheels, unless a
#      system ROS 2 Jazzy is used: see scripts/env.sh)
#   2. the wheels' foreign CMake include paths rewritten to this venv's
#   3. colcon build of ros2_ws/src into ros2_ws/install/
#   4. Debian's chromium for the browser test, when missing and the user is root
# Each step is skipped when its inputs have not changed (stamps in .venv/ and
# ros2_ws/install/). Environment: PYTHON (default python3; 3.10-3.12), SCARA_ROS.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
say() { printf '[setup] %s\n' "$*" >&2; }
did=  # set when a step had something to do: with nothing to do, set-up is silent

if [ -z "${SCARA_ROS:-}" ]; then
  if [ -f /opt/ros/jazzy/setup.bash ]; then SCARA_ROS=system; else SCARA_ROS=venv; fi
fi
export SCARA_ROS

# 1. the virtual environment
if [ ! -x .venv/bin/python ]; then
  python="${PYTHON:-python3}"
  version="$("$python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
  case "$version" in
    3.10|3.11|3.12) ;;
    *) say "Python $version: the ROS 2 Jazzy wheels exist for 3.10, 3.11 and 3.12;" \
           "set PYTHON=python3.12 (or similar)"; exit 1 ;;
  esac
  say "creating .venv with $python ($version), ROS from: $SCARA_ROS"; did=1
  if [ "$SCARA_ROS" = system ]; then
    "$python" -m venv --system-site-packages .venv
  else
    "$python" -m venv .venv
  fi
fi

requirements=(requirements.txt)
[ "$SCARA_ROS" = venv ] && requirements+=(requirements-ros.txt)
want="$(cat "${requirements[@]}" | sha256sum | cut -d' ' -f1) $SCARA_ROS"
if [ "$(cat .venv/.scara-requirements 2>/dev/null)" != "$want" ]; then
  say "installing ${requirements[*]}"; did=1
  .venv/bin/python -m pip install --quiet --disable-pip-version-check --upgrade pip
  args=()
  for r in "${requirements[@]}"; do args+=(-r "$r"); done
  .venv/bin/python -m pip install --quiet --disable-pip-version-check "${args[@]}"
  rm -f .venv/.scara-cmake-fixed
  echo "$want" > .venv/.scara-requirements
fi

# 2. the wheels' CMake exports name the build machine's include dirs
if [ "$SCARA_ROS" = venv ] && [ ! -f .venv/.scara-cmake-fixed ]; then
  .venv/bin/python scripts/fix_wheel_cmake.py >&2
  touch .venv/.scara-cmake-fixed; did=1
fi

# 3. the workspace
# shellcheck disable=SC1091
. scripts/env.sh
# interface packages the workspace carries for the pip runtime (ros2_ws/src/control_msgs,
# ros2_ws/src/rosbag2_interfaces,
# ros2_ws/src/tf2_msgs):
# built only when the ROS environment has none of its own (a full install has them)
skip=()
for pkg in control_msgs rosbag2_interfaces tf2_msgs; do
  IFS=: read -r -a prefixes <<< "${AMENT_PREFIX_PATH:-}"
  for prefix in "${prefixes[@]}"; do
    case "$prefix" in "$root/ros2_ws/install"*) continue ;; esac
    if [ -f "$prefix/share/$pkg/package.xml" ]; then skip+=("$pkg"); break; fi
  done
done
# (what tools leave in a source folder, e.g. colcon test's pytest there, is not a source)
sources="$( (cd ros2_ws/src && find . -type f ! -name '*.pyc' ! -path '*/__pycache__/*' \
  ! -path '*/.hypothesis/*' ! -path '*/.pytest_cache/*' \
  -print0 | sort -z | xargs -0 sha256sum) | sha256sum | cut -d' ' -f1)"
# config/scara.yaml is installed too (share/scara_description/config, for the launch file)
sources="$sources $(sha256sum config/scara.yaml | cut -d' ' -f1)"
want="$sources $(command -v python) $SCARA_ROS skip:${skip[*]:-}"
mkdir -p ros2_ws/log
if [ "$(cat ros2_ws/install/.scara-build 2>/dev/null)" != "$want" ]; then
  say "colcon build of ros2_ws"; did=1
  rm -f ros2_ws/install/.scara-build
  skipping=()
  [ ${#skip[@]} -gt 0 ] && skipping=(--packages-skip "${skip[@]}")
  (cd ros2_ws && colcon --log-base log build --event-handlers console_direct- "${skipping[@]}" \
      --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$(command -v python)" \
      > log/last_setup_build.txt 2>&1) || {
    say "colcon build failed; the end of ros2_ws/log/last_setup_build.txt:"
    tail -40 ros2_ws/log/last_setup_build.txt >&2
    exit 1
  }
  echo "$want" > ros2_ws/install/.scara-build
fi
# 4. a real browser for the viewer's test: Debian's chromium, when missing and we are root
if ! command -v chromium >/dev/null 2>&1 && ! command -v chromium-browser >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    say "installing chromium (Debian's package) for the browser test"; did=1
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium; } \
      > ros2_ws/log/last_setup_chromium.txt 2>&1 || {
      say "apt-get install chromium failed; the end of ros2_ws/log/last_setup_chromium.txt:"
      tail -20 ros2_ws/log/last_setup_chromium.txt >&2
      exit 1
    }
  else
    say "no chromium, and not root: the browser test will say it cannot run"
  fi
fi
if [ -n "$did" ]; then say "ready: . scripts/env.sh"; fi
