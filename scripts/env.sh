# shellcheck shell=bash
# Environment of the SCARA suite. Source it, do not run it:  . scripts/env.sh
#
# ROS 2 comes from the pip wheels in .venv/ (default), or from a system ROS 2 Jazzy
# install when /opt/ros/jazzy exists (override with SCARA_ROS=venv|system).
# Then the workspace overlay ros2_ws/install/ is sourced on top.

SCARA_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export SCARA_ROOT

if [ -z "${SCARA_ROS:-}" ]; then
  if [ -f /opt/ros/jazzy/setup.bash ]; then SCARA_ROS=system; else SCARA_ROS=venv; fi
fi
export SCARA_ROS

if [ "$SCARA_ROS" = system ]; then
  case $- in *u*) _scara_nounset=1; set +u ;; *) _scara_nounset= ;; esac
  # shellcheck disable=SC1091
  . /opt/ros/jazzy/setup.bash
  [ -n "$_scara_nounset" ] && set -u
  unset _scara_nounset
fi

if [ -f "${SCARA_VENV:-$SCARA_ROOT/.venv}/bin/activate" ]; then
  # shellcheck disable=SC1091
  . "${SCARA_VENV:-$SCARA_ROOT/.venv}/bin/activate"
  if [ "$SCARA_ROS" = venv ]; then
    # The wheels put ROS's share/ and lib/ under the venv prefix: make ament,
    # CMake and the dynamic loader look there.
    # (the venv's purelib, lib/python3.X/site-packages, found by a glob: starting Python
    # for it cost 60 ms of every script's start)
    _scara_site=
    for _d in "$VIRTUAL_ENV"/lib/python3.*/site-packages; do
      [ -d "$_d" ] && _scara_site="$_d"
    done
    _scara_libs="$VIRTUAL_ENV/lib"
    for _d in "$_scara_site"/ros_*.libs; do
      [ -d "$_d" ] && _scara_libs="$_scara_libs:$_d"
    done
    case ":${AMENT_PREFIX_PATH:-}:" in *":$VIRTUAL_ENV:"*) ;; *)
      export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;; esac
    case ":${CMAKE_PREFIX_PATH:-}:" in *":$VIRTUAL_ENV:"*) ;; *)
      export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}" ;; esac
    case ":${LD_LIBRARY_PATH:-}:" in *":$VIRTUAL_ENV/lib:"*) ;; *)
      export LD_LIBRARY_PATH="$_scara_libs${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" ;; esac
    unset _scara_site _scara_libs _d
  fi
fi

export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"

if [ -f "$SCARA_ROOT/ros2_ws/install/local_setup.bash" ]; then
  # colcon's and ROS's setup files read unset variables: let them, under `set -u` too.
  case $- in *u*) _scara_nounset=1; set +u ;; *) _scara_nounset= ;; esac
  # shellcheck disable=SC1091
  . "$SCARA_ROOT/ros2_ws/install/local_setup.bash"
  [ -n "$_scara_nounset" ] && set -u
  unset _scara_nounset
fi

# scara_private_domain LOW [ID]: a ROS_DOMAIN_ID of its own (ID, else random in
# LOW..LOW+99), discovery on loopback only, so parallel runs never hear each other.
scara_private_domain() {
  export ROS_DOMAIN_ID="${2:-$(( (RANDOM % 100) + $1 ))}"
  export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
  unset ROS_LOCALHOST_ONLY
}
