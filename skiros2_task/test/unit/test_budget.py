"""The problem budget (issue 8.4): goal parsing, forall expansion and problem generation are bounded in time and
size and stop on a cancel, for every member of the class: a huge forall, a nested one, a goal with thousands of
facts, a goal nested too deep or too long, the initial state of a large scene, a cancel during expansion."""

import threading

import pytest
from task_test_world import Scene

from skiros2_task.core.budget import MAX_GOAL_DEPTH, MAX_GOAL_TEXT, Budget, BudgetExceeded, Cancelled
from skiros2_task.core.domain import generate_domain
from skiros2_task.core.goals import GoalError
from skiros2_task.core.problem import generate_problem

HUGE_FORALL = "(forall (?a ?b ?c ?d - sumo:Object) (skiros:contain ?a ?b))"
NESTED_FORALL = ("(forall (?a - sumo:Object) (forall (?b - sumo:Object) (forall (?c - sumo:Object) "
                 "(forall (?d - sumo:Object) (and (skiros:contain ?a ?b) (not (skiros:contain ?c ?d)))))))")


@pytest.fixture(scope="module")
def big_scene():
    scene = Scene(n_products=20, n_locations=3)
    return scene, generate_domain(scene.wmi)


def _thousands_of_facts(scene, n):
    box, products = scene.box.id, scene.products
    return ", ".join(f"(skiros:contain {box} {products[i % len(products)].id})" for i in range(n))


@pytest.mark.parametrize("goal", [HUGE_FORALL, NESTED_FORALL], ids=["huge_forall", "nested_forall"])
def test_a_forall_past_the_size_budget_is_refused_before_it_expands(big_scene, goal):
    scene, pdomain = big_scene
    budget = Budget(timeout=60.0, max_facts=10_000)
    with pytest.raises(BudgetExceeded, match=r"expands to \d+ facts, more than the budget of 10000") as info:
        generate_problem(scene.wmi, pdomain, goal, budget=budget)
    assert info.value.kind == "size"
    assert budget.elapsed < 60.0 and budget.facts == 0  # refused before one fact was made


def test_a_goal_with_thousands_of_facts(big_scene):
    scene, pdomain = big_scene
    with pytest.raises(BudgetExceeded, match="more than 5000 goal facts during goal parsing"):
        generate_problem(scene.wmi, pdomain, _thousands_of_facts(scene, 8000), budget=Budget(60.0, 5000))
    # within the budget, a long goal is parsed and grounded (its repeated facts once each)
    task = generate_problem(scene.wmi, pdomain, _thousands_of_facts(scene, 4000), budget=Budget(60.0, 5000))
    assert len(task.problem.goal) == len(scene.products)


@pytest.mark.parametrize("goal, message", [
    ("(" * 10_000 + ")" * 10_000, f"nested deeper than {MAX_GOAL_DEPTH}"),
    ("(not " * 100 + "(p a-1)" + ")" * 100, f"nested deeper than {MAX_GOAL_DEPTH}"),
    ("(skiros:contain a-1 b-2)," * (MAX_GOAL_TEXT // 20), f"more than the limit of {MAX_GOAL_TEXT}"),
], ids=["deep_parentheses", "deep_not", "long_text"])
def test_goal_texts_past_the_parser_limits_are_refused(big_scene, goal, message):
    scene, pdomain = big_scene
    with pytest.raises(GoalError, match=message) as info:
        generate_problem(scene.wmi, pdomain, goal, budget=Budget(60.0, 10_000))
    assert len(str(info.value)) < 1000  # the message quotes a short part of the goal, not all of it


def test_the_time_budget_ends_a_long_expansion(big_scene):
    scene, pdomain = big_scene
    with pytest.raises(BudgetExceeded, match="goal expansion took longer than its budget of 0.5 s") as info:
        generate_problem(scene.wmi, pdomain, HUGE_FORALL, budget=Budget(timeout=0.5, max_facts=None))
    assert info.value.kind == "time"


def test_the_initial_state_counts_towards_the_size_budget(big_scene):
    scene, pdomain = big_scene
    goal = f"(skiros:contain {scene.box.id} {scene.products[0].id})"
    with pytest.raises(BudgetExceeded, match="more than 20 (initial|complement) facts"):
        generate_problem(scene.wmi, pdomain, goal, budget=Budget(60.0, 20))


def test_a_cancel_during_expansion_stops_it(big_scene):
    scene, pdomain = big_scene
    budget = Budget(timeout=120.0, max_facts=None)
    seen_expanding = threading.Event()

    def cancel_once_expanding():
        while not budget.cancelled.wait(0.01):
            if budget.phase == "goal expansion":
                seen_expanding.set()
                budget.cancelled.set()

    canceller = threading.Thread(target=cancel_once_expanding, daemon=True)
    canceller.start()
    try:
        with pytest.raises(Cancelled, match="cancelled during goal expansion"):
            generate_problem(scene.wmi, pdomain, HUGE_FORALL, budget=budget)
    finally:
        budget.cancelled.set()
        canceller.join(5.0)
    assert seen_expanding.is_set()


def test_a_cancel_before_the_start_stops_at_once(big_scene):
    scene, pdomain = big_scene
    budget = Budget()
    budget.cancelled.set()
    with pytest.raises(Cancelled, match="goal parsing"):
        generate_problem(scene.wmi, pdomain, HUGE_FORALL, budget=budget)
