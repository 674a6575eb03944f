"""Two robots on one world model and one simulation (two_robots_sim.launch, as fast as it can): mobile_panda
moves cube_red from tray_a to tray_b while mobile_panda_2 moves cube_blue from tray_c to tray_d; the tasks run
at the same time, each robot handles only its own cube, and both end in their trays with the world model
agreeing."""

import math

ROBOTS = ("mobile_panda", "mobile_panda_2")


def _span(progress):
    """(first start, last end) of the robot's task: its first skill running, its last skill done."""
    times = [t for t, _task, label, state, _code, _msg, _tick in progress if label in ("drive", "place") and state in (1, 3)]
    return min(times), max(times)


def test_two_robots_work_at_the_same_time_without_interfering(sim_system):
    system = sim_system(launch="two_robots_sim.launch", robots=ROBOTS)
    recorders = [system.recorder(robot, "cube_red", "cube_blue") for robot in ROBOTS]
    run = system.runner(robots="[mobile_panda, mobile_panda_2]",
                        goals='["(skiros:contain tray_b cube_red)", "(skiros:contain tray_d cube_blue)"]',
                        planner="sequence")
    records = [system.stop_recorder(r) for r in recorders]
    out = run.stdout
    assert run.returncode == 0, out + run.stderr + system.proc.output()[-3000:]
    last = out.strip().splitlines()[-1]
    assert "mobile_panda: success: cube_red is in tray_b" in last, last
    assert "mobile_panda_2: success: cube_blue is in tray_d" in last, last

    first, second = (_span(r["progress"]) for r in records)
    assert first[0] < second[1] and second[0] < first[1], f"the tasks did not overlap: {first} {second}"
    # each robot's hand came near its own cube only
    for record, other in ((records[0], "cube_blue"), (records[1], "cube_red")):
        assert record["held"][other] and min(d for _, d in record["held"][other]) > 0.3
    for record, own in ((records[0], "cube_red"), (records[1], "cube_blue")):
        assert min(d for _, d in record["held"][own]) < 0.01

    for obj, tray in (("cube_red", "tray_b"), ("cube_blue", "tray_d")):
        seen = system.check(obj, tray)
        assert seen["parents"] == [seen["container_id"]], seen
        assert math.dist(seen["object"][:2], seen["container"][:2]) < 0.03, seen
        assert math.dist(seen["object"], seen["believed"]) < 0.01, seen
