"""simple_params_example.launch under roslaunch: trajectory_coordinator's producer hands its trajectories to the
consumer through the blackboard; the consumer receives both, in the order they were produced, and the task ends in
success once the producer set Shutdown; a second run starts afresh; Ctrl-C stops everything cleanly."""

import ast
import re

PROGRESS = re.compile(r"^\[\s*[\d.]+\]\s+(\w+): (\w+) \((-?\d+)\) ?(.*)$")


def _trajectories(stdout, label, verb):
    """The dicts ``label`` reported as ``<verb> trajectory: {...}``, in the order printed."""
    out = []
    for line in stdout.splitlines():
        m = PROGRESS.match(line)
        if m and m.group(1) == label and m.group(4).startswith(f"{verb} trajectory: "):
            out.append(ast.literal_eval(m.group(4)[len(f"{verb} trajectory: "):]))
    return out


def test_the_consumer_receives_both_trajectories_in_order_and_the_task_succeeds(launch_example):
    example = launch_example("simple_params_example.launch")
    seen = []
    for _ in range(2):                                  # the second run reuses the instances with a fresh blackboard
        run = example.skill("trajectory_coordinator")
        assert run.returncode == 0, run.stdout + run.stderr + example.output()[-3000:]
        out = run.stdout
        assert out.splitlines()[-1].endswith("Success"), out
        produced = _trajectories(out, "trajectory_generator", "Added")
        consumed = _trajectories(out, "trajectory_consumer", "Consumed")
        assert len(produced) == 2, out
        assert all(list(t) == ["Trajectory"] and len(t["Trajectory"]) == 5 for t in produced), produced
        assert consumed == produced, out
        assert "trajectory_generator: Success" in out and "Done: 2 trajectories produced" in out, out
        assert "trajectory_consumer: Success" in out, out
        seen.extend(t["Trajectory"] for t in produced)
    assert len({tuple(t) for t in seen}) == 4, "a run handed over a trajectory of an earlier run"
    example.stop_cleanly()
