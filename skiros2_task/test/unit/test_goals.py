"""Parsing of the AssignTask goal strings."""

import pytest

from skiros2_task.core.goals import Forall, GoalError, GoalFact, parse_goals


def test_the_originals_goal_forms():
    goals = parse_goals("(skiros:contain skiros:LargeBox-80 skiros:Starter-145), (Empty rparts:GripperEffector-5),"
                        "(forall (?x - skiros:Product) (skiros:contain skiros:LargeBox-51 ?x))")
    assert goals == [
        GoalFact("skiros:contain", ("skiros:LargeBox-80", "skiros:Starter-145")),
        GoalFact("Empty", ("rparts:GripperEffector-5",)),
        Forall((("?x", "skiros:Product"),), (GoalFact("skiros:contain", ("skiros:LargeBox-51", "?x")),)),
    ]


def test_not_and_lists_and_several_variables():
    goals = parse_goals(["(not (skiros:contain a-1 b-2))", " (and (p a-1) (not (q a-1 b-2)))"])
    assert goals == [GoalFact("skiros:contain", ("a-1", "b-2"), False), GoalFact("p", ("a-1",)),
                     GoalFact("q", ("a-1", "b-2"), False)]
    (fa,) = parse_goals("(forall (?x ?y - skiros:Product ?l - skiros:Location) (and (p ?x) (not (q ?l ?y))))")
    assert fa.variables == (("?x", "skiros:Product"), ("?y", "skiros:Product"), ("?l", "skiros:Location"))
    assert fa.body == (GoalFact("p", ("?x",)), GoalFact("q", ("?l", "?y"), False))


@pytest.mark.parametrize("text, message", [
    ("", "no goal"),
    (" , ", "no goal"),
    ("(skiros:contain a-1 b-2", "unbalanced '\\('"),
    ("(skiros:contain a-1 b-2))", "unbalanced '\\)'"),
    ("skiros:contain a-1 b-2", "is not a fact"),
    ("()", "empty parentheses"),
    ("(p a-1 b-2 c-3)", "got 3 argument"),
    ("(p)", "got 0 argument"),
    ("(p (a-1) b-2)", "got 2 argument"),
    ("(p a-1) (q b-2)", "text after the closing"),
    ("(or (p a-1) (p b-2))", "'or' is not supported"),
    ("(not (p a-1) (p b-2))", "not takes one fact"),
    ("(not (and (p a-1) (p b-2)))", "single fact"),
    ("(p ?x)", "variable \\?x is not bound"),
    ("(forall (?x) (p ?x))", "have no type"),
    ("(forall (x - T) (p x))", "must start with '\\?'"),
    ("(forall (?x - T))", "forall reads"),
    ("(forall (?x - T ?x - U) (p ?x))", "appears twice"),
    ("((p a-1))", "starts with a predicate name"),
])
def test_malformed_goals_raise_a_clear_error(text, message):
    with pytest.raises(GoalError, match=message):
        parse_goals(text)
