#!/usr/bin/env bash
# Sets the workspace up on a fresh machine, idempotently: the Python environment (ROS 2 Jazzy from the sourced install,
# or the Jazzy wheels in .venv), the pinned requirements, and a colcon build of every package. Quick when nothing changed.
set -euo pipefail
ws=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv="$ws/.venv"
cd "$ws"

python=${PYTHON:-python3}
if ! "$python" -c 'import sys; sys.exit(not ((3, 10) <= sys.version_info[:2] <= (3, 13)))'; then
  echo "setup: need Python 3.10-3.13, found $("$python" --version 2>&1)" >&2
  exit 1
fi

if [ ! -x "$venv/bin/python" ]; then
  flags=()
  [ "${ROS_DISTRO:-}" = jazzy ] && flags=(--system-site-packages)
  if ! "$python" -m venv "${flags[@]}" "$venv" 2>/dev/null; then
    rm -rf "$venv"
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
      echo "setup: installing python3-venv (Debian/Ubuntu ship venv separately)"
      apt-get update -qq && apt-get install -y -qq python3-venv >/dev/null
      "$python" -m venv "${flags[@]}" "$venv"
    else
      echo "setup: '$python -m venv' failed; install python3-venv (sudo apt-get install python3-venv) and run again" >&2
      exit 1
    fi
  fi
  touch "$venv/COLCON_IGNORE"
fi

# Install the pinned set only when requirements.txt changed since the last successful install.
reqs="$ws/requirements.txt"
if [ "${ROS_DISTRO:-}" = jazzy ]; then
  reqs="$venv/requirements-without-ros.txt"
  grep -v '^ros-jazzy-' "$ws/requirements.txt" > "$reqs"
fi
stamp="$venv/.requirements.sha256"
want=$(sha256sum "$reqs" | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: installing the pinned requirements into .venv"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check --upgrade pip
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$reqs"
  echo "$want" > "$stamp"
fi

# shellcheck source=/dev/null
source "$venv/bin/activate"
mkdir -p "$ws/log"
# A sourced Jazzy has the whole tf2_msgs; the pip path builds src/tf2_msgs (its TFMessage) with the C compiler and CMake.
skip=()
if [ "${ROS_DISTRO:-}" = jazzy ]; then
  skip=(--packages-skip tf2_msgs)
elif ! command -v cmake >/dev/null || ! command -v c++ >/dev/null; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "setup: installing cmake and a C/C++ compiler (for src/tf2_msgs)"
    apt-get update -qq && apt-get install -y -qq cmake build-essential >/dev/null
  else
    echo "setup: src/tf2_msgs needs cmake and a C/C++ compiler (sudo apt-get install cmake build-essential)" >&2
    exit 1
  fi
fi
# CMake finds the wheels' packages, and rosidl their type supports, through these (env.sh sets the latter too).
export CMAKE_PREFIX_PATH="$venv${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
case ":${AMENT_PREFIX_PATH:-}:" in
  *":$venv:"*) ;;
  *) export AMENT_PREFIX_PATH="${AMENT_PREFIX_PATH:+$AMENT_PREFIX_PATH:}$venv" ;;
esac
colcon --log-base "$ws/log" build --symlink-install --base-paths "$ws/src" "${skip[@]}" \
  --build-base "$ws/build" --install-base "$ws/install" --event-handlers console_direct- > "$ws/log/colcon-build.txt" 2>&1 \
  || { cat "$ws/log/colcon-build.txt" >&2; echo "setup: colcon build failed" >&2; exit 1; }
