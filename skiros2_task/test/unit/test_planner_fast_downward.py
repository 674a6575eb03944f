"""The optional Fast Downward back end (PyPI ``up-fast-downward``): the same plans, bounds and cancellation as
pyperplan. Skipped, with the reason in the test report, where the package is not installed; the set-up installs it
for the tests (``skiros2/skiros2/requirements-planners.txt``)."""

import os
import threading

import pytest
from task_test_world import Scene, huge_grounding

from skiros2_task.core import planner as planner_module
from skiros2_task.core.domain import generate_domain
from skiros2_task.core.planner import FastDownwardPlanner, PlanningError, PyperplanPlanner, make_planner
from skiros2_task.core.problem import generate_problem

installed = pytest.mark.skipif(
    planner_module.fast_downward_driver() is None,
    reason="up-fast-downward is not installed (pip install -r skiros2/skiros2/requirements-planners.txt)")


def _pick_and_place(n_products=3, n_locations=2):
    scene = Scene(n_products=n_products, n_locations=n_locations)
    task = generate_problem(scene.wmi, generate_domain(scene.wmi),
                            f"(forall (?x - skiros:Product) (skiros:contain {scene.box.id} ?x))")
    return scene, task


def _replay(task, plan):
    """Applies the plan to the initial state (preconditions checked); returns the final facts."""
    facts = {(lit.predicate, lit.args) for lit in task.problem.init}
    for step in plan:
        action = task.domain.actions[step.action]
        bind = dict(zip(action.keys, step.args, strict=True))
        for lit in action.preconditions:
            assert (lit.predicate, tuple(bind[a] for a in lit.args)) in facts, (step, lit)
        deletes = {(lit.predicate, tuple(bind[a] for a in lit.args)) for lit in action.effects if not lit.positive}
        adds = {(lit.predicate, tuple(bind[a] for a in lit.args)) for lit in action.effects if lit.positive}
        facts = (facts - deletes) | adds
    return facts


@installed
def test_fast_downward_plans_reach_the_goal_like_pyperplans():
    _scene, task = _pick_and_place()
    fd = FastDownwardPlanner(timeout=60)
    plan = fd.plan(task)
    facts = _replay(task, plan)
    assert all((lit.predicate, lit.args) in facts for lit in task.problem.goal)
    assert {s.action for s in plan} == {s.action for s in PyperplanPlanner(timeout=60).plan(task)}
    assert fd.last_stats.operators > 0 and fd.last_stats.process > 0


@installed
def test_fast_downward_says_unsolvable_and_keeps_the_files(tmp_path):
    scene = Scene()
    task = generate_problem(scene.wmi, generate_domain(scene.wmi), f"(not (skiros:hasA {scene.arm.id} "
                                                                    f"{scene.gripper.id}))")
    with pytest.raises(PlanningError, match="Fast Downward proved it") as info:
        FastDownwardPlanner(directory=str(tmp_path)).plan(task)
    assert info.value.reason == "unsolvable" and os.path.isfile(tmp_path / "domain.pddl")


@installed
def test_an_already_true_goal_is_an_empty_plan():
    scene = Scene()
    task = generate_problem(scene.wmi, generate_domain(scene.wmi), f"(skiros:contain {scene.table.id} "
                                                                    f"{scene.products[0].id})")
    assert FastDownwardPlanner().plan(task) == []


def _downward_processes(directory):
    pids = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().decode(errors="replace")
        except OSError:
            continue
        if directory in cmd and ("fast-downward" in cmd or "downward" in cmd):
            pids.append(pid)
    return pids


@installed
def test_the_timeout_kills_every_process_of_fast_downward(tmp_path):
    with pytest.raises(PlanningError, match="timed out after 0.5 s \\(fast-downward, lama-first\\)") as info:
        FastDownwardPlanner(timeout=0.5, directory=str(tmp_path)).plan(huge_grounding(40))
    assert info.value.reason == "timeout"
    assert not _downward_processes(str(tmp_path))


@installed
def test_the_memory_cap_is_enforced(tmp_path):
    planner = FastDownwardPlanner(memory_limit=300 * 1024 ** 2, timeout=120, directory=str(tmp_path))
    with pytest.raises(PlanningError, match="out of memory \\(cap 314572800 bytes\\)") as info:
        planner.plan(huge_grounding())
    assert info.value.reason == "memory"


@installed
def test_a_cancel_stops_fast_downward(tmp_path):
    from skiros2_common.testing import wait_for

    planner = FastDownwardPlanner(timeout=120, directory=str(tmp_path))
    result = []

    def run():
        try:
            planner.plan(huge_grounding(40))
        except PlanningError as e:
            result.append(e.reason)

    worker = threading.Thread(target=run)
    worker.start()
    assert wait_for(lambda: _downward_processes(str(tmp_path)), 30.0)
    planner.cancel()
    worker.join(30.0)
    assert result == ["cancelled"]
    assert wait_for(lambda: not _downward_processes(str(tmp_path)), 10.0)


def test_a_missing_fast_downward_is_refused_with_what_to_install(monkeypatch):
    monkeypatch.setattr(planner_module, "fast_downward_driver", lambda: None)
    with pytest.raises(PlanningError, match="fast-downward is not installed: install the optional planners") as info:
        make_planner("fast-downward")
    assert info.value.reason == "planner"
    with pytest.raises(PlanningError, match="Unknown planner 'ff'; the planners are: fast-downward, pyperplan"):
        make_planner("ff")
