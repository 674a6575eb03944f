"""Every processor and decorator over several ticks, against children scripted to succeed, fail or run."""

import time

import pytest
from py_trees import composites, decorators
from skiros2_skill_test_lib import journal
from skiros2_skill_test_lib.primitives import gate

from skiros2_common.core.abstract_skill import State
from skiros2_skill.core import processors
from skiros2_skill.core.skill import (
    FailureIsSuccess,
    Inverter,
    NoFail,
    NoProcessor,
    ParallelFf,
    ParallelFs,
    RetryOnFail,
    Selector,
    SelectorStar,
    Sequential,
    Serial,
    SerialStar,
    SuccessIsFailure,
    Timeout,
)

S, F, R = State.Success, State.Failure, State.Running


def starts(name):
    return len(journal.events(name, "start"))


def ticks_of(task, n):
    return [task.tick() for _ in range(n)]


@pytest.mark.parametrize("processor, symbol", [
    (NoProcessor(), ""), (Serial(), "->"), (SerialStar(), "->*"), (Sequential(), "->*"), (Selector(), "?"),
    (SelectorStar(), "?*"), (ParallelFf(), "|ff|"), (ParallelFs(), "|fs|"), (NoFail(Serial()), "NoFail(->)"),
    (NoFail(), "NoFail(->*)"), (RetryOnFail(3), "RetryOnFail(3)"), (RetryOnFail(), "RetryOnFail(-1)"),
    (FailureIsSuccess(Serial()), "FailureIsSuccess(->)"), (SuccessIsFailure(), "SuccessIsFailure(->*)"),
    (Inverter(ParallelFf()), "Inverter(|ff|)"), (Timeout(2.0, Selector()), "Timeout(?)"),
])
def test_symbols(processor, symbol):
    assert processor.printType() == symbol


def test_processors_build_py_trees_composites():
    kids = []
    top, container = Serial().build("s", kids)
    assert isinstance(top, composites.Sequence) and not top.memory and top is container
    top, _ = SerialStar().build("s", [])
    assert isinstance(top, composites.Sequence) and top.memory
    top, _ = SelectorStar().build("s", [])
    assert isinstance(top, composites.Selector) and top.memory
    top, _ = ParallelFf().build("p", [])
    assert isinstance(top, composites.Parallel) and top.policy.synchronise
    top, container = NoFail(Serial()).build("n", [])
    assert isinstance(top, decorators.FailureIsSuccess) and isinstance(container, composites.Sequence)
    top, container = RetryOnFail(2).build("r", [])
    assert isinstance(top, decorators.Retry) and top.num_failures == 3 and container.memory
    top, _ = Timeout(1.5).build("t", [])
    assert isinstance(top, decorators.Timeout) and top.duration == 1.5
    assert NoProcessor().build("x", []) == (None, None)
    with pytest.raises(TypeError):
        NoFail("->")
    assert set(processors.__all__) >= {"Serial", "SerialStar", "Sequential", "Selector", "SelectorStar",
                                       "ParallelFf", "ParallelFs", "NoFail", "RetryOnFail"}


# --- sequences ----------------------------------------------------------------------------------
def test_serial_star_remembers_finished_children(build):
    task = build.task(build.node(SerialStar(), build.scripted("a", 2), build.scripted("b", 2)))
    assert ticks_of(task, 3) == [R, R, S]
    assert starts("a") == 1 and starts("b") == 1
    assert journal.events("b", "execute") == [("execute", "b")] * 2


def test_serial_star_stops_at_first_failure(build):
    task = build.task(build.node(SerialStar(), build.scripted("a"), build.scripted("b", 1, "failure"),
                                 build.scripted("c")))
    assert task.tick() is F
    assert starts("c") == 0
    assert task.root.children[0].children[1].progress_code == -3


def test_serial_restarts_finished_children_every_tick(build):
    task = build.task(build.node(Serial(), build.scripted("a"), build.scripted("b", 3)))
    assert ticks_of(task, 3) == [R, R, S]
    assert starts("a") == 3  # re-ticked (and so restarted) while b runs: the original's reactive sequence
    assert starts("b") == 1


def test_serial_preempts_running_later_sibling(build):
    task = build.task(build.node(Serial(), build.gate("a", "success"), build.scripted("b", 100, "running")))
    assert task.tick() is R
    gate.NOW["a"] = "running"
    assert task.tick() is R
    assert journal.events("b", "preempt") == [("preempt", "b")]
    assert journal.events("b", "end") == [("end", "b")]


# --- selectors ----------------------------------------------------------------------------------
def test_selector_returns_first_success(build):
    task = build.task(build.node(Selector(), build.scripted("a", 1, "failure"), build.scripted("b", 2),
                                 build.scripted("c")))
    assert ticks_of(task, 2) == [R, S]
    assert starts("c") == 0


def test_selector_all_fail(build):
    task = build.task(build.node(Selector(), build.scripted("a", 1, "failure"), build.scripted("b", 1, "failure")))
    assert task.tick() is F


def test_selector_is_reactive_and_preempts(build):
    task = build.task(build.node(Selector(), build.gate("a", "failure"), build.scripted("b", 100, "running")))
    assert task.tick() is R
    gate.NOW["a"] = "success"
    assert task.tick() is S
    assert starts("a") == 2
    assert journal.events("b", "preempt") == [("preempt", "b")]


def test_selector_star_does_not_retry_failed_children(build):
    task = build.task(build.node(SelectorStar(), build.gate("a", "failure"), build.scripted("b", 3)))
    gate.NOW["a"] = "failure"
    assert ticks_of(task, 3) == [R, R, S]
    assert starts("a") == 1


# --- parallels ----------------------------------------------------------------------------------
def test_parallel_ff_waits_for_all_without_restarting(build):
    task = build.task(build.node(ParallelFf(), build.scripted("a", 1), build.scripted("b", 3), build.scripted("c", 2)))
    assert ticks_of(task, 3) == [R, R, S]
    assert starts("a") == 1 and starts("c") == 1  # the original restarts succeeded children: fixed
    assert len(journal.events("a", "execute")) == 1


def test_parallel_ff_fails_and_preempts_running(build):
    task = build.task(build.node(ParallelFf(), build.scripted("a", 100, "running"), build.scripted("b", 2, "failure")))
    assert ticks_of(task, 2) == [R, F]
    assert journal.events("a", "preempt") == [("preempt", "a")]
    assert journal.events("a", "end") == [("end", "a")]


def test_parallel_fs_first_to_finish_wins(build):
    task = build.task(build.node(ParallelFs(), build.scripted("a", 100, "running"), build.scripted("b", 2)))
    assert ticks_of(task, 2) == [R, S]
    assert journal.events("a", "preempt") == [("preempt", "a")]


def test_parallel_fs_failure(build):
    task = build.task(build.node(ParallelFs(), build.scripted("a", 100, "running"), build.scripted("b", 1, "failure")))
    assert task.tick() is F
    assert len(journal.events("a", "preempt")) == 1


# --- decorators ---------------------------------------------------------------------------------
def test_nofail_turns_failure_into_success_and_passes_running(build):
    task = build.task(build.node(NoFail(Serial()), build.scripted("a", 2, "failure")))
    assert ticks_of(task, 2) == [R, S]
    task = build.task(build.node(NoFail(Serial()), build.scripted("x", 1)))
    assert task.tick() is S


def test_failure_is_success(build):
    task = build.task(build.node(FailureIsSuccess(), build.scripted("a", 1, "failure")))
    assert task.tick() is S


def test_success_is_failure(build):
    task = build.task(build.node(SuccessIsFailure(), build.scripted("a", 2)))
    assert ticks_of(task, 2) == [R, F]


def test_inverter(build):
    assert build.task(build.node(Inverter(), build.scripted("a"))).tick() is F
    assert build.task(build.node(Inverter(), build.scripted("b", 1, "failure"))).tick() is S
    task = build.task(build.node(Inverter(), build.scripted("c", 2)))
    assert ticks_of(task, 2) == [R, F]


def test_timeout_preempts_a_slow_child(build):
    task = build.task(build.node(Timeout(0.05), build.scripted("a", 10**6, "running")))
    assert task.tick() is R
    time.sleep(0.08)
    assert task.tick() is F
    assert journal.events("a", "preempt") == [("preempt", "a")]
    assert journal.events("a", "end") == [("end", "a")]


def test_timeout_lets_a_quick_child_finish(build):
    task = build.task(build.node(Timeout(5.0, Serial()), build.scripted("a", 2)))
    assert ticks_of(task, 2) == [R, S]


def test_retry_on_fail_restarts_from_the_first_child(build):
    task = build.task(build.node(RetryOnFail(5), build.scripted("a"), build.gate("b", "failure", "failure",
                                                                               "success")))
    assert ticks_of(task, 3) == [R, R, S]
    assert starts("a") == 3 and starts("b") == 3


def test_retry_on_fail_gives_up(build):
    task = build.task(build.node(RetryOnFail(2), build.scripted("a", 1, "failure")))
    assert ticks_of(task, 3) == [R, R, F]
    assert starts("a") == 3  # first attempt + 2 retries


def test_nested_processors(build):
    task = build.task(build.node(SerialStar(),
                                 build.node(ParallelFf(), build.scripted("a", 2), build.scripted("b", 1)),
                                 build.node(Selector(), build.scripted("c", 1, "failure"), build.scripted("d"))))
    assert ticks_of(task, 2) == [R, S]
    assert [starts(n) for n in "abcd"] == [1, 1, 1, 1]


def test_empty_compound_succeeds(build):
    assert build.task(build.node(SerialStar())).tick() is S
    assert build.task().tick() is S
