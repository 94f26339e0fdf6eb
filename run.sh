#!/usr/bin/env bash
# Set everything up and run the main job (the README's first command): for now the pose estimator on a rendered
# approach, printing its estimate against the truth. Arguments go to pose_demo (--help lists them).
set -euo pipefail
ws=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
"$ws/scripts/setup.sh"
# shellcheck source=scripts/env.sh
source "$ws/scripts/env.sh"
cd "$ws"
exec "$ws/install/landing_bringup/lib/landing_bringup/pose_demo" "$@"
