#!/usr/bin/env bash
# Sets up the workspace (scripts/setup.sh), then runs every package's tests through colcon and the system tests in
# test/; fails when any test fails or when no test ran. Extra arguments go to pytest for the system tests.
set -euo pipefail
ws=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$ws/scripts/setup.sh"
# shellcheck source=scripts/env.sh
source "$ws/scripts/env.sh"
# Every test picks a domain of its own (and land a free one): none may join the shell's, where a user's graph may run.
unset ROS_DOMAIN_ID LANDING_DEFAULT_DOMAIN
cd "$ws"
results="$ws/build/test_results"
rm -rf "$results" "$ws"/build/*/pytest.xml
mkdir -p "$results"

status=0
colcon --log-base "$ws/log" test --base-paths "$ws/src" --build-base "$ws/build" --install-base "$ws/install" \
  --metas "$ws/colcon.meta" --executor sequential --return-code-on-test-failure --event-handlers console_direct+ \
  || status=1
python -m pytest -p no:cacheprovider -q -W ignore::DeprecationWarning:lark "$ws/test" \
  --junitxml="$results/system_tests.xml" "$@" || status=1

summary=$(colcon test-result --test-result-base "$ws/build" --all | tail -n 1 || true)
echo "$summary"
read -r tests errors failures skipped < <(echo "$summary" | sed -E 's/[^0-9]+/ /g')
passed=$((tests - errors - failures - skipped))
echo "tests: $passed passed, $((failures + errors)) failed, $skipped skipped"
if [ "$tests" -eq 0 ]; then
  echo "test: no test ran" >&2
  exit 1
fi
exit $status
