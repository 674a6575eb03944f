#!/usr/bin/env bash
# The SkiROS2 demo from nothing: sets up the workspace (idempotent), then runs demo.py headless: by default use
# case A on the pybullet simulator (exit code: the demo runner's), with --quick the tour without a simulator.
set -euo pipefail
case "${1:-}" in
    -h|--help)
        cat <<'TXT'
Usage: demo.sh [--quick] [--keep] [--gui] [--goal GOAL] [--mode plan|recover|stop] [--obstacle]

Sets up the workspace (setup.sh), then runs the demo on a private roscore, headless, and stops everything at
the end. The exit code says whether what it showed worked (0), the last line says how.

Default: use case A of the SkiROS2 paper on the pybullet simulator. A mobile Panda gets the goal "the red cube
in tray_b"; the task manager plans drive, pick, drive, place from the world model; the skill manager runs the
plan on the simulated robot; the demo runner prints the plan and the progress, checks the cube in the
simulation and in the world model, and ends with "RESULT: success ..." or "RESULT: failure <why>".
  --goal GOAL  another goal (task manager syntax; element labels such as cube_red may stand for ids)
  --mode M     plan (use case A), recover (use case B: a failed place puts the cube in the safe tray), stop (use
               case B: the task is stopped while the robot holds the cube; it is put down in the safe tray)
  --obstacle   a board over tray_b, in the way of placing (use case B, with --mode recover)
  --gui        RViz and the pybullet window (needs a display and rviz: apt-get install rviz)

  --quick      the quick tour instead, without a simulator: a world model and a skill manager, a scene, a skill
               whose start location is inferred from the world model, then task planning with the planning
               example's fake skills and the task_plan skill
  --keep       leave the system running until Ctrl-C (e.g. to look at it in RViz)
TXT
        exit 0 ;;
esac
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
env_file=$("$here/setup.sh" | tail -n 1)
# shellcheck disable=SC1090
source "$env_file"
exec python3 "$here/demo.py" "$@"
