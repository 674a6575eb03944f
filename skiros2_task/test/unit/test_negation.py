"""Negative preconditions and goals compiled into complement predicates, then planned by pyperplan."""

from skiros2_task.core.negation import compile_negations, negated_predicates
from skiros2_task.core.pddl import ROOT_TYPE, Action, Domain, Literal, Parameter, Predicate, Problem
from skiros2_task.core.planner import GroundAction, PyperplanPlanner
from skiros2_task.core.problem import PlanningTask


def _switches():
    """Switches that can be turned on only while the lamp is off (a negative precondition)."""
    domain = Domain("lamps", types={"Switch": ROOT_TYPE, "Lamp": ROOT_TYPE, "Other": ROOT_TYPE})
    domain.add_predicate(Predicate("on", (("Switch",),)))
    domain.add_predicate(Predicate("lit", (("Lamp",),)))
    domain.add_predicate(Predicate("wired", (("Switch",), ("Lamp",))))
    domain.add_action(Action("turn_on", (Parameter("S", ("Switch",)), Parameter("L", ("Lamp",))),
                             [Literal("wired", ("S", "L")), Literal("lit", ("L",), False)],
                             [Literal("on", ("S",)), Literal("lit", ("L",))]))
    domain.add_action(Action("turn_off", (Parameter("S", ("Switch",)), Parameter("L", ("Lamp",))),
                             [Literal("on", ("S",)), Literal("wired", ("S", "L"))],
                             [Literal("on", ("S",), False), Literal("lit", ("L",), False)]))
    problem = Problem("p01", {"s1": "Switch", "s2": "Switch", "l1": "Lamp", "l2": "Lamp", "x": "Other"},
                      [Literal("wired", ("s1", "l1")), Literal("wired", ("s2", "l2")), Literal("lit", ("l2",)),
                       Literal("on", ("s2",))],
                      [Literal("lit", ("l1",)), Literal("on", ("s2",), False)])
    return domain, problem


def test_complements_are_added_maintained_and_initialised():
    domain, problem = _switches()
    assert negated_predicates(domain) == ["lit"]
    assert negated_predicates(domain, problem) == ["lit", "on"]
    d, p, complements = compile_negations(domain, problem)
    assert complements == {"lit": "not-lit", "on": "not-on"}
    assert d.predicates["not-lit"].arg_types == (("Lamp",),)
    on = d.actions["turn_on"]
    assert on.preconditions == [Literal("wired", ("S", "L")), Literal("not-lit", ("L",))]
    assert Literal("not-lit", ("L",), False) in on.effects and Literal("not-on", ("S",), False) in on.effects
    off = d.actions["turn_off"]
    assert Literal("not-lit", ("L",)) in off.effects and Literal("not-on", ("S",)) in off.effects
    init = set(p.init)
    assert Literal("not-lit", ("l1",)) in init and Literal("not-lit", ("l2",)) not in init
    assert Literal("not-on", ("s1",)) in init and Literal("not-on", ("s2",)) not in init
    assert not any("x" in lit.args for lit in p.init)  # only type-compatible objects
    assert p.goal == [Literal("lit", ("l1",)), Literal("not-on", ("s2",))]
    assert domain.actions["turn_on"].preconditions[1].positive is False  # the input is not modified


def test_an_add_wins_over_a_delete_of_the_same_fact():
    domain = Domain("d", types={"T": ROOT_TYPE})
    domain.add_predicate(Predicate("p", (("T",),)))
    domain.add_action(Action("touch", (Parameter("X", ("T",)),), [Literal("p", ("X",), False)],
                             [Literal("p", ("X",), False), Literal("p", ("X",))]))
    d, _, _ = compile_negations(domain, Problem("p", {"a": "T"}))
    assert d.actions["touch"].effects.count(Literal("not-p", ("X",))) == 0
    assert Literal("not-p", ("X",), False) in d.actions["touch"].effects


def test_pyperplan_plans_with_compiled_negative_preconditions_and_goals():
    domain, problem = _switches()
    d, p, _ = compile_negations(domain, problem)
    plan = PyperplanPlanner(timeout=30).plan(PlanningTask(d, p))
    assert sorted(plan, key=str) == [GroundAction("turn_off", ("s2", "l2")), GroundAction("turn_on", ("s1", "l1"))]
