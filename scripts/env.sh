# Source this file (bash) to use the built workspace in this shell:
#   source scripts/env.sh
# It activates .venv/ (ROS 2 Jazzy from PyPI wheels) and sources
# ros2_ws/install/setup.bash, so node executables, rclpy and the
# quadmanip_msgs types resolve as they would on a full ROS 2 install.
_quadmanip_repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [[ ! -f "$_quadmanip_repo/ros2_ws/install/setup.bash" ]]; then
  echo "quadmanip: not built yet; run scripts/setup.sh first" >&2
  return 1 2>/dev/null || exit 1
fi
# shellcheck disable=SC1091
source "$_quadmanip_repo/.venv/bin/activate"
if [[ "${ROS_DISTRO:-}" != "jazzy" ]]; then
  # The wheels install an ament index into the venv prefix.
  case ":${AMENT_PREFIX_PATH:-}:" in
    *":$VIRTUAL_ENV:"*) ;;
    *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
  esac
fi
# colcon's setup files read unset variables: relax `set -u` while sourcing them.
case $- in *u*) _quadmanip_nounset=1; set +u ;; *) _quadmanip_nounset=0 ;; esac
# shellcheck disable=SC1091
source "$_quadmanip_repo/ros2_ws/install/setup.bash"
(( _quadmanip_nounset )) && set -u
unset _quadmanip_repo _quadmanip_nounset
