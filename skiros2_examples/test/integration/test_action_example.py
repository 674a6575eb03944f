"""action_example.launch under roslaunch: test_action_skill sends InputParam as the goal of the example server's
actionlib/TestAction, OutputParam follows the server's feedback, the task ends in success with the result; a
preempt of the skill cancels the goal on the server; Ctrl-C stops everything cleanly."""

import re

COUNT_LINE = re.compile(r"test_action_skill: Running \(\d+\) (\d+)$")


def _start(launch_example, *args):
    example = launch_example("action_example.launch", *args)
    example.wait_log("serving /test_action_server", 30.0)
    return example


def test_output_param_follows_the_feedback_and_the_task_succeeds(launch_example):
    example = _start(launch_example)
    monitor = example.probe("monitor", "test_action_skill")
    example.wait_log("debug on", 30.0)                 # the progress carries the parameters from now on

    run = example.skill("test_action_skill", "InputParam=10")
    assert run.returncode == 0, run.stdout + run.stderr + example.output()[-3000:]
    assert run.stdout.splitlines()[-1].endswith("Success"), run.stdout
    example.wait_log("goal 10 succeeded with 20")
    assert "goal 10 received" in example.output()

    records = [r for r in monitor.records() if r["params"]]
    assert records, "no progress with parameters"
    assert all(r["params"]["InputParam"] == [10] for r in records), records
    outputs = [r["params"]["OutputParam"][0] for r in records]
    fed = [r for r in records if r["msg"].isdigit()]    # the ticks that handled a feedback: message = the count
    assert len(fed) >= 3, records
    assert all(r["params"]["OutputParam"] == [int(r["msg"])] for r in fed), fed
    assert all(10 < int(r["msg"]) <= 20 for r in fed), fed
    assert outputs == sorted(outputs), outputs         # counts only go up
    final = records[-1]
    assert final["state"] == 1 and final["msg"] == "Finished. State: SUCCEEDED Result: 20", final
    assert final["params"]["OutputParam"] == [20], final

    # a goal at or above the server's count_to: nothing to count, the result is the goal itself
    run = example.skill("test_action_skill", "InputParam=25")
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Finished. State: SUCCEEDED Result: 25" in run.stdout.splitlines()[-2], run.stdout
    example.stop_cleanly()


def test_a_preempt_cancels_the_goal_on_the_server(launch_example):
    example = _start(launch_example, "rate:=2")      # 10 s to count to 20: the preempt comes well before the end
    proc, lines = example.skill_started("test_action_skill", "InputParam=0")
    task = re.match(r"task (\d+) on /test_robot", lines.wait_for(lambda line: line.startswith("task "), 30.0))
    assert task, lines.seen
    first = int(COUNT_LINE.search(lines.wait_for(COUNT_LINE.search, 30.0)).group(1))
    assert 0 < first < 20, lines.seen

    stop = example.cli("stop", task.group(1))
    assert stop.returncode == 0, stop.stdout + stop.stderr
    assert proc.wait(30) == 1, lines.seen                          # the CLI reports the preempted task
    example.wait_log("goal 0 preempted at")
    at = int(re.search(r"goal 0 preempted at (\d+)", example.output()).group(1))
    assert first <= at < 20
    assert "goal 0 succeeded" not in example.output()
    assert lines.wait_for(lambda line: "test_action_skill:" in line and "Stopped" in line, 5.0)

    # the server takes the next goal as usual
    run = example.skill("test_action_skill", "InputParam=18")
    assert run.returncode == 0, run.stdout + run.stderr
    example.wait_log("goal 18 succeeded with 20")
    example.stop_cleanly()
