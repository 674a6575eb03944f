#!/usr/bin/env bash
# The SkiROS2 demo from nothing: sets up the workspace (idempotent), then runs demo.py headless
# (world model, skills, task planning).
set -euo pipefail
case "${1:-}" in
    -h|--help)
        cat <<'TXT'
Usage: demo.sh [--keep]

Sets up the workspace (setup.sh), then starts a private roscore, the world model and a skill
manager, builds a scene, runs a skill whose start location is inferred from the world model, and
shows the result (scene tree, tf frames, a SPARQL query). Then the task manager plans a goal with the
planning example's skills (skiros2_examples), the task_plan skill runs the plan, and the world model
shows the result. Everything is stopped at the end.
  --keep   leave the system running until Ctrl-C (e.g. to look at it in RViz)
TXT
        exit 0 ;;
esac
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
env_file=$("$here/setup.sh" | tail -n 1)
# shellcheck disable=SC1090
source "$env_file"
exec python3 "$here/demo.py" "$@"
