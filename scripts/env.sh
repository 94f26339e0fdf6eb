# Sourced by the run and test commands, and by a user's shell: the workspace's Python, its colcon install, the ROS
# packages of the virtualenv, and the DDS settings (docs/architecture.md, "DDS"). It leaves the caller's shell
# options as they were and may be sourced again.
_landing_options=$(set +o)
_landing_ws=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# The virtualenv's and colcon's scripts read unset variables: sourced without nounset.
set +u
# shellcheck source=/dev/null
source "$_landing_ws/.venv/bin/activate"
# shellcheck source=/dev/null
source "$_landing_ws/install/setup.bash"
# The ROS packages installed into the virtualenv (sensor_msgs and the others) have their ament index there.
case ":${AMENT_PREFIX_PATH:-}:" in
  *":$_landing_ws/.venv:"*) ;;
  *) export AMENT_PREFIX_PATH="${AMENT_PREFIX_PATH:+$AMENT_PREFIX_PATH:}$_landing_ws/.venv" ;;
esac
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
# The domain `land` runs its graph in, unless the shell has one: every shell that sourced this sees that graph
# (ros2 topic list, RViz). It is a default, marked as such (LANDING_DEFAULT_DOMAIN): a second ./run.sh at once finds
# it taken and takes a free one, printing it; a domain the user chose (ROS_DOMAIN_ID=43 ./run.sh) is refused if taken.
if [ -z "${ROS_DOMAIN_ID:-}" ]; then
  export ROS_DOMAIN_ID=42 LANDING_DEFAULT_DOMAIN=42
fi
export FASTRTPS_DEFAULT_PROFILES_FILE="$_landing_ws/config/fastdds.xml"
export FASTDDS_DEFAULT_PROFILES_FILE="$_landing_ws/config/fastdds.xml"
eval "$_landing_options"
unset _landing_options _landing_ws
