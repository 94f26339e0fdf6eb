#!/usr/bin/env bash
# Set everything up and run the main job (the README's first command): a simulated AR.Drone lands on the marker
# through the whole graph, over the real wire protocol. Arguments go to `land` (--help lists them).
set -euo pipefail
ws=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
"$ws/scripts/setup.sh"
# shellcheck source=scripts/env.sh
source "$ws/scripts/env.sh"
cd "$ws"
exec "$ws/install/landing_bringup/lib/landing_bringup/land" "$@"
