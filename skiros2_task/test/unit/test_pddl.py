"""The PDDL model: the name map and the serialization, checked with pyperplan's own parser and grounder."""

import pytest
from pyperplan import grounding
from pyperplan.pddl.parser import Parser

from skiros2_task.core.pddl import (
    ROOT_TYPE,
    Action,
    Domain,
    Literal,
    NameMap,
    Parameter,
    PddlError,
    Predicate,
    Problem,
    domain_to_pddl,
    problem_to_pddl,
)


def _parse(tmp_path, domain_text, problem_text):
    (tmp_path / "d.pddl").write_text(domain_text)
    (tmp_path / "p.pddl").write_text(problem_text)
    parser = Parser(str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"))
    return parser.parse_problem(parser.parse_domain())


def _small():
    domain = Domain("skiros", types={"skiros:Location": ROOT_TYPE, "skiros:LargeBox": "skiros:Location",
                                     "skiros:Product": ROOT_TYPE, "rparts:GripperEffector": ROOT_TYPE})
    domain.add_predicate(Predicate("skiros:contain", (("skiros:Location", "rparts:GripperEffector"),
                                                      ("skiros:Product",))))
    domain.add_predicate(Predicate("Empty", (("rparts:GripperEffector",),)))
    domain.add_action(Action(
        "pick_fake",
        (Parameter("Container", ("skiros:Location",)), Parameter("Object", ("skiros:Product",)),
         Parameter("Gripper", ("rparts:GripperEffector",))),
        [Literal("skiros:contain", ("Container", "Object")), Literal("Empty", ("Gripper",))],
        [Literal("skiros:contain", ("Container", "Object"), False), Literal("skiros:contain", ("Gripper", "Object")),
         Literal("Empty", ("Gripper",), False)]))
    problem = Problem("p01", {"skiros:LargeBox-80": "skiros:LargeBox", "skiros:Product-3": "skiros:Product",
                              "rparts:GripperEffector-5": "rparts:GripperEffector"},
                      [Literal("skiros:contain", ("skiros:LargeBox-80", "skiros:Product-3")),
                       Literal("Empty", ("rparts:GripperEffector-5",))],
                      [Literal("skiros:contain", ("rparts:GripperEffector-5", "skiros:Product-3"))])
    return domain, problem


def test_names_are_valid_pddl_and_map_back():
    names = NameMap()
    iris = ["skiros:contain", "skiros:LargeBox-80", "rparts:GripperEffector", "Empty", "cora:Robot-1",
            "http://x.org/a#b c", "1st", "pick_fake"]
    made = [names.pddl(i) for i in iris]
    assert names.pddl("skiros:LargeBox-80") == "skiros_largebox-80"
    assert names.pddl("skiros:contain") == "skiros_contain"
    for pddl_name, iri in zip(made, iris, strict=True):
        assert pddl_name == pddl_name.lower() and pddl_name[0].isalpha()
        assert all(c.isalnum() or c in "_-" for c in pddl_name)
        assert names.original(pddl_name) == iri
        assert names.original(pddl_name.upper()) == iri  # pyperplan lowercases its input
    assert len(set(made)) == len(made) == len(names)


def test_names_that_collide_or_are_reserved_get_a_suffix():
    names = NameMap()
    a, b, c = names.pddl("skiros:Box"), names.pddl("skiros:box"), names.pddl("skiros_box")
    assert len({a, b, c}) == 3
    assert [names.original(x) for x in (a, b, c)] == ["skiros:Box", "skiros:box", "skiros_box"]
    assert names.pddl("object") == "object-2" and names.pddl("thing") == "thing-2"
    assert names.original("object-2") == "object"
    with pytest.raises(KeyError):
        names.original("object")
    with pytest.raises(KeyError):
        names.original("never_made")


def test_domain_and_problem_round_trip_through_pyperplans_parser(tmp_path):
    domain, problem = _small()
    names = NameMap()
    parsed = _parse(tmp_path, domain_to_pddl(domain, names), problem_to_pddl(problem, domain, names))
    pd = parsed.domain
    back = {names.original(t): (names.original(pd.types[t].parent.name)
                                if pd.types[t].parent.name not in (ROOT_TYPE, "object") else pd.types[t].parent.name)
            for t in pd.types if t not in ("object", ROOT_TYPE)}
    assert back == domain.types
    assert pd.types[ROOT_TYPE].parent.name == "object"
    assert {names.original(p) for p in pd.predicates} == {"skiros:contain", "Empty"}
    contain = pd.predicates[names.pddl("skiros:contain")]
    assert {names.original(t.name) for t in contain.signature[0][1]} == {"skiros:Location", "rparts:GripperEffector"}
    action = pd.actions[names.pddl("pick_fake")]
    assert [names.original(p.name) for p in action.precondition] == ["skiros:contain", "Empty"]
    assert {names.original(p.name) for p in action.effect.dellist} == {"skiros:contain", "Empty"}
    assert {names.original(p.name) for p in action.effect.addlist} == {"skiros:contain"}
    assert {names.original(o) for o in parsed.objects} == set(problem.objects)
    init = {(names.original(p.name),) + tuple(names.original(a) for a, _ in p.signature) for p in parsed.initial_state}
    assert init == {("skiros:contain", "skiros:LargeBox-80", "skiros:Product-3"), ("Empty", "rparts:GripperEffector-5")}
    goal = [(names.original(p.name),) + tuple(names.original(a) for a, _ in p.signature) for p in parsed.goal]
    assert goal == [("skiros:contain", "rparts:GripperEffector-5", "skiros:Product-3")]
    task = grounding.ground(parsed)  # the LargeBox object matches the Location parameter through the type tree
    assert [op.name for op in task.operators] == [
        "(pick_fake skiros_largebox-80 skiros_product-3 rparts_grippereffector-5)"]


def test_a_type_named_object_is_renamed_and_grounds(tmp_path):
    domain = Domain("d", types={"object": ROOT_TYPE})
    domain.add_predicate(Predicate("p", (("object",),)))
    domain.add_action(Action("a", (Parameter("X", ("object",)),), [Literal("p", ("X",))],
                             [Literal("p", ("X",), False)]))
    problem = Problem("p01", {"o1": "object"}, [Literal("p", ("o1",))], [])
    names = NameMap()
    text = domain_to_pddl(domain, names)
    assert "object-2 - thing" in text
    task = grounding.ground(_parse(tmp_path, text, problem_to_pddl(problem, domain, names)),
                            remove_irrelevant_operators=False)
    assert [op.name for op in task.operators] == ["(a o1)"]


def test_writing_rejects_what_pyperplan_cannot_read():
    domain, problem = _small()
    domain.actions["pick_fake"].preconditions.append(Literal("Empty", ("Gripper",), False))
    with pytest.raises(PddlError, match="negative precondition.*compile"):
        domain_to_pddl(domain, NameMap())
    domain, problem = _small()
    problem.goal.append(Literal("Empty", ("rparts:GripperEffector-5",), False))
    with pytest.raises(PddlError, match="negative literal"):
        problem_to_pddl(problem, domain, NameMap())
    domain, problem = _small()
    problem.init.append(Literal("skiros:contain", ("skiros:Product-3",)))
    with pytest.raises(PddlError, match="1 arguments, skiros:contain takes 2"):
        problem_to_pddl(problem, domain, NameMap())
    problem.init[-1] = Literal("Empty", ("skiros:Nowhere-1",))
    with pytest.raises(PddlError, match="not an object"):
        problem_to_pddl(problem, domain, NameMap())
    domain.actions["pick_fake"].effects.append(Literal("skiros:hasA", ("Gripper", "Object")))
    with pytest.raises(PddlError, match="unknown predicate skiros:hasA"):
        domain_to_pddl(domain, NameMap())
    domain, _ = _small()
    domain.types["skiros:Product"] = "skiros:Missing"
    with pytest.raises(PddlError, match="parent skiros:Missing is not a type"):
        domain_to_pddl(domain, NameMap())
    domain.types["skiros:Missing"] = "skiros:Product"
    with pytest.raises(PddlError, match="cycle"):
        domain_to_pddl(domain, NameMap())
