#!/usr/bin/env bash
# Runs all tests of the SkiROS2 workspace from nothing: set-up (idempotent), lint, pytest.
set -euo pipefail

usage() {
    cat <<'TXT'
Usage: test.sh [--help] [PYTEST_ARGS...]

Sets up the workspace (skiros2/skiros2/scripts/setup.sh --planners: apt packages, venv with the
optional planner back ends, catkin build),
runs `ruff check`, `mypy` on the typed API (skiros2/skiros2/mypy.ini) and then pytest over every
package (unit tests without ROS, integration tests that start their own roscore and nodes on free
ports). Exits non-zero when anything fails.
Tests run in SKIROS2_TEST_WORKERS parallel processes (default 3; one test file per process, each
process with its own roscore). Extra arguments go to pytest, e.g. `test.sh -k world_model -x`.
TXT
}
case "${1:-}" in -h|--help) usage; exit 0 ;; esac

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
env_file=$("$here/setup.sh" --planners | tail -n 1)  # the optional planners are tested too
# shellcheck disable=SC1090
source "$env_file"
cd "$SKIROS2_SRC"

echo "[skiros2 test] ruff check --target-version py310"
ruff check --target-version py310 --quiet .

echo "[skiros2 test] mypy (the typed API: skiros2/skiros2/mypy.ini)"
mypy --config-file skiros2/skiros2/mypy.ini --cache-dir "$SKIROS2_WS/mypy_cache"

echo "[skiros2 test] pytest"
# Integration tests start their own masters; keep ROS logs out of the user's ~/.ros.
export ROS_HOME="${ROS_HOME_FOR_TESTS:-$SKIROS2_WS/test_ros_home}"
mkdir -p "$ROS_HOME"
set +e
workers=${SKIROS2_TEST_WORKERS:-3}
if [ "$workers" -gt 1 ]; then
    python3 -m pytest -n "$workers" --dist loadfile "$@"
else
    python3 -m pytest "$@"
fi
rc=$?
set -e
if [ "$rc" = 5 ]; then
    echo "[skiros2 test] ERROR: pytest collected no tests" >&2
    exit 1
fi
exit "$rc"
