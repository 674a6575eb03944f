"""Use case B on the simulator (pick_place_sim.launch, as fast as it can): reactive execution.

- A board over tray_b is in the way of placing: ``place`` fails with its hold condition's code (-2, the arm's
  contact force above 15 N, kept by ``monitor_force``) within two ticks of the wrist force passing the limit (the
  monitor reads it at the next tick, place fails at the tick after: counted in the task's progress messages),
  the arm stops (the cube never goes through the board), the cube stays in the hand, and the recovery branch of
  ``place_or_recover`` puts it into the safe tray.
- A Stop while the robot holds the cube: the task ends, the stop guard starts ``put_down_safely``, and the cube
  ends in the safe tray, never dropped on the way.
"""

import math

FORCE_LIMIT = 15.0
BOARD_TOP = 0.72          # worlds/pick_place.yaml: the board's centre at z 0.71, 2 cm thick
CUBE_HALF = 0.025


def _first(progress, label, state=None, code=None, after=0.0):
    """(time, message, tick) of the first progress of ``label`` with that state and code."""
    for t, _task, lab, st, cd, msg, tick in progress:
        if t >= after and lab == label and (state is None or st == state) and (code is None or cd == code):
            return t, msg, tick
    return None, None, None


def _held_between(record, obj, start, end):
    """The object's distances to the tool from ``start`` to ``end``, with a margin at both ends: the progress
    that marks them reaches the recorder some milliseconds after the fact (on a loaded machine, more), while the
    simulation runs about ten times faster than real time."""
    return [d for t, d in record["held"][obj] if start + 0.2 <= t <= end - 0.1]


def _in_safe_tray(system):
    seen = system.check("cube_red", "safe_tray")
    assert seen["parents"] == [seen["container_id"]], seen
    assert math.dist(seen["object"][:2], seen["container"][:2]) < 0.03, seen
    assert math.dist(seen["object"], seen["believed"]) < 0.01, seen


def test_the_force_hold_condition_stops_place_and_the_recovery_puts_the_cube_in_the_safe_tray(sim_system, assert_in_hand):
    system = sim_system("obstacle:=true")
    recorder = system.recorder("mobile_panda", "cube_red")
    run = system.runner(goal="(skiros:contain tray_b cube_red)", mode="recover")
    record = system.stop_recorder(recorder)
    out = run.stdout
    assert run.returncode == 0, out + run.stderr + system.proc.output()[-3000:]
    last = out.strip().splitlines()[-1]
    assert "recovered after place failed ([ContactForceBelowLimit]" in last and "in safe_tray" in last, last

    progress = record["progress"]
    started, _, _ = _first(progress, "place", state=3)
    failed, message, failed_tick = _first(progress, "place", state=2, code=-2)
    assert started is not None and failed is not None, progress[-30:]
    assert "ContactForceBelowLimit" in message
    crossed = next((t for t, f in record["wrench"] if started <= t <= failed and f > FORCE_LIMIT), None)
    assert crossed is not None, "the wrist force never passed the limit before place failed"
    # monitor_force reads the latest wrench at every tick (so it sees the force at most one tick after it passed
    # the limit); place fails at the next tick: its progress messages say so, in the order the ticks ran
    readings = [(tick, float(msg.split()[0])) for _t, _task, label, _st, _cd, msg, tick in progress
                if label == "monitor_force" and msg.endswith(" N") and _t >= started]
    seen_at = next(tick for tick, force in readings if force > FORCE_LIMIT)
    assert failed_tick - seen_at <= 1, f"place failed {failed_tick - seen_at} ticks after monitor_force saw the force"

    # the arm stopped on the board: the cube never came down through it
    over_tray_b = [z for t, x, y, z in record["where"]["cube_red"]
                   if started <= t and abs(x + 0.3) < 0.15 and abs(y + 1.05) < 0.15]
    assert over_tray_b and min(over_tray_b) > BOARD_TOP + CUBE_HALF - 0.005, min(over_tray_b)
    # ... and it stayed in the hand until the recovery opened the gripper over the safe tray
    closed, _, _ = _first(progress, "gripper_close", state=1)
    reopened, _, _ = _first(progress, "gripper_open", state=3, after=failed)
    assert closed is not None and reopened is not None
    assert_in_hand(_held_between(record, "cube_red", closed, reopened))
    _in_safe_tray(system)


def test_a_stop_while_holding_puts_the_cube_down_in_the_safe_tray(sim_system, assert_in_hand):
    system = sim_system()
    recorder = system.recorder("mobile_panda", "cube_red")
    run = system.runner(goal="(skiros:contain tray_b cube_red)", mode="stop", stop_after=0.3)
    record = system.stop_recorder(recorder)
    out = run.stdout
    assert run.returncode == 0, out + run.stderr + system.proc.output()[-3000:]
    assert "STOP: the robot holds cube_red" in out and "put_down_safely: succeeded" in out, out
    assert "in safe_tray" in out.strip().splitlines()[-1]
    log = system.proc.output()
    assert "ended while holding cube_red: started put_down_safely" in log, log[-3000:]

    progress = record["progress"]
    closed, _, _ = _first(progress, "gripper_close", state=1)
    put_down, _, _ = _first(progress, "put_down_safely", state=3)
    reopened, _, _ = _first(progress, "gripper_open", state=3, after=put_down or 0.0)
    assert closed is not None and put_down is not None and reopened is not None
    assert_in_hand(_held_between(record, "cube_red", closed, reopened))  # never dropped
    _in_safe_tray(system)
