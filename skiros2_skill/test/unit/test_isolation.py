"""A skill's failure of any kind fails its node and its task, never the caller of ``Task.tick``; a tick blocked in a
skill is reported, interrupted, or abandoned (the engine without a skill manager; the ticker with one is tested in
``test/integration/test_isolation.py``)."""

import threading

import pytest
from skiros2_skill_test_lib import journal
from skiros2_skill_test_lib.faults import ENTERED, EXCEPTIONS, RELEASE, RaisingCondition, RaisingProcessor, reset_events

from skiros2_common.core.abstract_skill import State
from skiros2_skill.core.skill import ParallelFf

PHASE_CODES = {"onStart": -404, "execute": -405, "onEnd": -405, "onPreempt": -406}
CASES = [(e, p) for e in EXCEPTIONS for p in PHASE_CODES]


@pytest.fixture(autouse=True)
def _events():
    reset_events()
    yield
    RELEASE.set()  # a test that failed must not leave a skill blocked


def misbehave(build, name, exception, phase):
    return build.skill("Misbehave", "misbehave", Name=name, Exception=exception, Phase=phase)


def on_worker(fn, timeout=10.0):
    """``fn()`` on another thread, as the skill manager's ticker runs it; its result (or exception)."""
    out = {}

    def run():
        try:
            out["value"] = fn()
        except BaseException as exc:  # noqa: BLE001 - handed to the test
            out["error"] = exc

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(timeout)
    assert not t.is_alive(), "the tick did not return"
    if "error" in out:
        raise AssertionError(f"the tick raised {out['error']!r}")
    return out["value"]


@pytest.mark.parametrize("exception,phase", CASES)
def test_an_exception_of_any_kind_fails_its_node_and_task(build, instanciator, exception, phase):
    node = misbehave(build, "bad", exception, phase)
    task = build.task(build.node(ParallelFf(), node, build.scripted("good", 10**6, "running")))
    if phase == "onPreempt":
        assert on_worker(lambda: task.tick()) is State.Running
        task.preempt()
        assert on_worker(lambda: task.tick()) is State.Failure
    else:
        assert on_worker(lambda: task.run(10)) is State.Failure
    assert node.state is State.Failure and node.progress_code == PHASE_CODES[phase]
    assert f"{exception}: {exception} in {phase}" in node.progress_msg
    assert journal.events("bad", "end")  # onEnd was called (and may have raised again)
    good = task.root.children[0].children[1]
    assert good.state is State.Failure  # the sibling was preempted, exactly once
    assert journal.events("good", "preempt") == [("preempt", "good")]
    assert all(i.state is not State.Running for i in instanciator.get_instances("skiros:Misbehave"))
    assert on_worker(lambda: build.task(build.scripted("next")).run()) is State.Success


def test_an_exception_in_on_reset_is_a_start_error(build, instanciator):
    instanciator.get_instance("misbehave").raise_on_reset = "SystemExit"
    node = misbehave(build, "bad", "SystemExit", "none")
    task = build.task(node)
    assert on_worker(lambda: task.run(5)) is State.Failure
    assert node.progress_code == -404 and "SystemExit: SystemExit in onReset" in node.progress_msg


@pytest.mark.parametrize("kind", ["pre", "hold", "post"])
def test_a_condition_that_raises_fails_its_node(build, kind):
    node = build.scripted("c", 2)
    {"pre": node.addPreCondition, "hold": node.addHoldCondition, "post": node.addPostCondition}[kind](
        RaisingCondition(SystemExit))
    task = build.task(node)
    assert on_worker(lambda: task.run(10)) is State.Failure
    expected = {"pre": -404, "hold": -2, "post": -405}[kind]
    assert node.progress_code == expected and "SystemExit in a condition" in node.progress_msg


@pytest.mark.parametrize("exception", ["SystemExit", "CustomStop", "RuntimeError"])
def test_a_processor_that_raises_ends_its_task(build, exception):
    parent = build.node(RaisingProcessor(EXCEPTIONS[exception]), build.scripted("child"))
    task = build.task(parent)
    assert on_worker(lambda: task.tick()) is State.Failure
    assert task.root.progress_code == -1 and task.root.progress_msg == "End"
    assert task.message == (f"End: Error in the tree at the processor of :Skill:raising: {exception}: {exception} "
                            "in a processor")
    assert journal.events("child") == []


def test_ctrl_c_on_the_main_thread_preempts_the_tree_and_goes_on(build):
    """A script that ticks a task itself stops on Ctrl-C, after the skills were cleaned up."""
    node = misbehave(build, "bad", "KeyboardInterrupt", "execute")
    other = build.scripted("other", 10**6, "running")
    task = build.task(build.node(ParallelFf(), other, node))
    with pytest.raises(KeyboardInterrupt):
        task.run(5)
    assert node.state is State.Failure and journal.events("bad", "end")
    assert journal.events("other", "preempt") == [("preempt", "other")]


# --- a blocked tick --------------------------------------------------------------------------------
def _tick_in_background(task):
    thread = threading.Thread(target=task.tick, daemon=True)
    thread.start()
    assert ENTERED.wait(5.0), "the skill did not start blocking"
    return thread


def test_a_blocked_tick_is_reported_without_waiting_for_it(build):
    task = build.task(misbehave(build, "slow", "SystemExit", "block"))
    task.blocked_after = 0.0
    thread = _tick_in_background(task)
    snapshot = task.snapshot()  # does not wait for the tick
    assert snapshot[0]["progress_message"].startswith("Blocked: execute of skiros:Misbehave:misbehave has not "
                                                      "returned for")
    assert snapshot[1]["progress_message"] == snapshot[0]["progress_message"] and snapshot[1]["state"] == 3
    assert task.print_tree().startswith("Blocked: execute of skiros:Misbehave:misbehave")
    assert task.activity() == "execute of skiros:Misbehave:misbehave" and task.busy_for() > 0
    RELEASE.set()
    thread.join(5.0)
    assert not thread.is_alive() and task.state is State.Running
    assert task.activity() is None and task.busy_for() == 0.0
    assert not task.snapshot()[0]["progress_message"].startswith("Blocked")


def test_a_blocked_tick_is_interrupted_and_the_tree_preempted(build):
    other = build.scripted("other", 10**6, "running")
    task = build.task(build.node(ParallelFf(), other, misbehave(build, "slow", "SystemExit", "block")))
    thread = _tick_in_background(task)  # other starts and runs, then slow blocks in its first execute
    assert task.interrupt()
    thread.join(5.0)
    assert not thread.is_alive() and task.state is State.Failure
    assert journal.events("slow", "returned") == []  # execute was stopped
    assert journal.events("slow", "preempt") == [("preempt", "slow")]
    assert journal.events("slow", "end") == [("end", "slow")]
    assert journal.events("other", "preempt") == [("preempt", "other")]
    assert not task.interrupt()  # once per task


def test_an_abandoned_task_is_reported_ended_and_preempted_when_its_tick_returns(build):
    task = build.task(misbehave(build, "stuck", "SystemExit", "block_in_c"))
    thread = _tick_in_background(task)
    task.interrupt()  # pending until the wait in C returns
    task.abandon("given up")
    assert task.state is State.Failure and task.finished and task.message == "given up"
    snapshot = task.snapshot()
    assert (snapshot[0]["state"], snapshot[0]["progress_code"], snapshot[0]["progress_message"]) == (
        2, -1, "given up")
    assert (snapshot[1]["state"], snapshot[1]["progress_code"]) == (2, -406)
    RELEASE.set()
    thread.join(5.0)
    assert not thread.is_alive()
    assert journal.events("stuck", "returned") == []  # the pending interrupt stopped execute after the wait
    assert journal.events("stuck", "preempt") == [("preempt", "stuck")]
    assert task.state is State.Failure and task.tick() is State.Failure
