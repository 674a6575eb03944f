"""Use case A on the simulator (pick_place_sim.launch, as fast as it can): the goal "cube_red in tray_b" is planned
as drive, pick, drive, place and executed; the cube ends at rest in tray_b near its centre, the world model has
it there, and its world-model pose agrees with the simulation's -- checked by the runner and, independently, by
the checker (sim_tools/checker.py) and the recorder.
"""

import math
import re


def test_use_case_a_plans_runs_and_the_cube_ends_in_tray_b(sim_system, assert_in_hand):
    system = sim_system()
    recorder = system.recorder("mobile_panda", "cube_red")
    run = system.runner(goal="(skiros:contain tray_b cube_red)")
    record = system.stop_recorder(recorder)
    out = run.stdout
    assert run.returncode == 0, out + run.stderr + system.proc.output()[-3000:]
    last = out.strip().splitlines()[-1]
    assert last.startswith("RESULT: success: cube_red is in tray_b"), last
    steps = re.findall(r"^\s+\d\. (\w+)\(", out, re.M)
    assert steps == ["drive", "pick", "drive", "place"], out
    for skill in ("locate", "gripper_close", "wm_move_object", "base_move_to", "monitor_force"):
        assert f"{skill}: succeeded" in out, skill

    seen = system.check("cube_red", "tray_b")
    assert seen["parents"] == [seen["container_id"]], seen
    assert math.dist(seen["object"][:2], seen["container"][:2]) < 0.03, seen
    assert seen["container"][2] < seen["object"][2] < seen["container"][2] + 0.06, seen
    assert math.dist(seen["object"], seen["believed"]) < 0.01, seen

    # it was carried, not pushed: in the hand all along from workstation A to B
    where = record["where"]["cube_red"]
    held = dict((round(t, 2), d) for t, d in record["held"]["cube_red"])
    assert_in_hand([held.get(round(t, 2)) for t, x, y, z in where if -0.6 < y < 0.6])
    assert record["ticks"], "no tick of the skill manager was seen"
