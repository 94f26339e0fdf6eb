# Sourced by the run and test commands: the workspace's Python, its colcon install, and the DDS settings (docs/architecture.md, "DDS").
ws=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=/dev/null
source "$ws/.venv/bin/activate"
# colcon's setup script reads unset variables, so it is sourced without nounset.
set +u
# shellcheck source=/dev/null
source "$ws/install/setup.bash"
set -u
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
export FASTRTPS_DEFAULT_PROFILES_FILE="$ws/config/fastdds.xml"
export FASTDDS_DEFAULT_PROFILES_FILE="$ws/config/fastdds.xml"
