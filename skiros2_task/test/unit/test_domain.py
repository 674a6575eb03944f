"""Domain generation from skills registered in the (in-process, real) world model."""

import pytest
import task_test_skills
from pyperplan.pddl.parser import Parser
from task_test_world import Scene

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_task.core.domain import PredicateSource, build_type_hierarchy, generate_domain
from skiros2_task.core.negation import compile_negations
from skiros2_task.core.pddl import ROOT_TYPE, Literal, NameMap, PddlError, Problem, domain_to_pddl


def test_actions_params_and_literals_come_from_the_registered_skills():
    scene = Scene(skills=("drive", "pick", "place", "wait", "inspect"))
    pd = generate_domain(scene.wmi)
    d = pd.domain
    assert sorted(d.actions) == ["drive", "pick", "place"]
    assert pd.skill_types == {"drive": "skiros:Drive", "pick": "skiros:Pick", "place": "skiros:Place"}
    pick = d.actions["pick"]
    assert {p.key: p.types for p in pick.parameters} == {
        "Container": ("skiros:Location",), "Object": ("skiros:Product",), "Arm": ("rparts:ArmDevice",),
        "Gripper": ("rparts:GripperEffector",), "Robot": ("sumo:Agent",)}
    assert set(pick.preconditions) == {
        Literal("skiros:hasA", ("Robot", "Arm")), Literal("skiros:hasA", ("Arm", "Gripper")),
        Literal("Empty", ("Gripper",)), Literal("skiros:contain", ("Container", "Object")),
        Literal("skiros:at", ("Robot", "Container")), Literal("Idle", ("Arm",)),
        Literal("has-skill-pick", ("Robot",))}
    assert set(pick.effects) == {
        Literal("Empty", ("Gripper",), False), Literal("skiros:contain", ("Gripper", "Object")),
        Literal("skiros:contain", ("Container", "Object"), False), Literal("Idle", ("Arm",))}
    assert Literal("Empty", ("Gripper",), False) in d.actions["place"].preconditions
    assert Literal("skiros:at", ("Robot", "TargetLocation"), False) in d.actions["drive"].preconditions
    assert pd.sources == {
        "skiros:at": PredicateSource("relation", "skiros:at"),
        "skiros:hasA": PredicateSource("relation", "skiros:hasA"),
        "skiros:contain": PredicateSource("relation", "skiros:contain"),
        "Empty": PredicateSource("property_value", "skiros:ContainerState", "Empty"),
        "Idle": PredicateSource("property_value", "skiros:StateProperty", "Idle"),
        "skiros:FrameId": PredicateSource("has_property", "skiros:FrameId"),
        **{f"has-skill-{k}": PredicateSource("has_skill", "skiros:hasSkill", k) for k in ("drive", "pick", "place")},
    }
    assert pd.skill_robots == {k: {scene.robot.id} for k in ("drive", "pick", "place", "wait")}
    # a predicate used with several argument types takes them all
    assert d.predicates["skiros:contain"].arg_types == (("rparts:GripperEffector", "skiros:Location"),
                                                        ("skiros:Product",))
    assert d.types["skiros:Location"] == ROOT_TYPE and d.types["sumo:Agent"] == ROOT_TYPE


def test_what_the_planner_cannot_use_is_skipped_with_a_reason():
    scene = Scene(skills=("drive", "pick", "place", "wait", "inspect"))
    skipped = {(s.skill, s.condition): s.reason for s in generate_domain(scene.wmi).skipped}
    assert "numeric (function) condition" in skipped[("pick", "Light")]
    assert "skiros:Weight < 5.0" in skipped[("pick", "Light")]
    assert "contradicts a precondition" in skipped[("pick", "")]  # the Lock option's Busy hold condition
    assert "at least one usable precondition and one effect" in skipped[("wait", "")]
    assert "not available for planning" in skipped[("inspect", "")]
    assert all(str(s).startswith("skill ") for s in generate_domain(scene.wmi).skipped)


class Odd(SkillDescription):
    """Conditions on a non-Element parameter, and of kinds the planner does not use."""

    def createDescription(self):
        self.addParam("Duration", 1.0, ParamTypes.Required)
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Optional)
        self.addPreCondition(self.getRelationCond("Timed", "skiros:contain", "Robot", "Duration", True))
        self.addPreCondition(self.getIsSpecifiedCond("Given", "Object", True))
        self.addPreCondition(self.getPropCond("Named", "skiros:FrameId", "Object", "!=", "x", True))
        self.addPostCondition(self.getHasPropCond("Framed", "skiros:FrameId", "Object", True))


def test_conditions_on_non_element_params_and_other_kinds_are_skipped():
    scene = Scene(skills=())
    scene.wmi.register_skill(scene.robot, Odd(), "odd")
    pd = generate_domain(scene.wmi)
    skipped = {(s.skill, s.condition): s.reason for s in pd.skipped}
    assert "Duration, not an Element parameter" in skipped[("odd", "Timed")]
    assert "skiros:ConditionIsSpecified does not describe the world state" in skipped[("odd", "Given")]
    assert "only '=' on a string value" in skipped[("odd", "Named")]
    assert "0 preconditions, 1 effects" in skipped[("odd", "")]
    assert pd.domain.actions == {}


def test_the_same_skill_on_two_robots_is_one_action():
    scene = Scene(skills=("drive",))
    other = scene.wmi.add("cora:Robot", "skiros:other_robot", {"skiros:SkillMgr": "other_robot"})
    scene.wmi.register_skill(other, task_test_skills.Drive(), "drive", manager="/other_robot")
    assert len(scene.wmi.resolve_elements(Element("skiros:Drive"))) == 2
    pd = generate_domain(scene.wmi)
    assert list(pd.domain.actions) == ["drive"]
    assert pd.skill_robots == {"drive": {scene.robot.id, other.id}}


def test_the_generated_domain_compiles_to_pddl_that_pyperplan_parses(tmp_path):
    domain = generate_domain(Scene().wmi).domain
    with pytest.raises(PddlError, match="negative precondition"):
        domain_to_pddl(domain, NameMap())
    compiled, _, complements = compile_negations(domain, Problem("p01"))
    assert complements == {"skiros:at": "not-skiros:at", "Empty": "not-Empty"}
    names = NameMap()
    (tmp_path / "domain.pddl").write_text(domain_to_pddl(compiled, names))
    parsed = Parser(str(tmp_path / "domain.pddl")).parse_domain()
    assert {names.original(a) for a in parsed.actions} == {"drive", "pick", "place"}
    assert {names.original(p) for p in parsed.predicates} == set(compiled.predicates)
    assert names.pddl("not-Empty") == "not-empty"
    assert parsed.types["thing"].parent.name == "object"  # pyperplan's implicit root, never declared


def test_the_type_tree_follows_the_ontology_and_uses_either_for_multiple_parents():
    hierarchy = {"A": {"A", "B", "C", "D"}, "B": {"B", "D"}, "C": {"C", "D"}, "D": {"D"}, "E": {"E"}}
    parents, expand = build_type_hierarchy(["D", "A", "B", "C", "E"], lambda c: hierarchy[c])
    assert parents == {"A": ROOT_TYPE, "B": "A", "C": "A", "D": "B", "E": ROOT_TYPE}
    assert expand["A"] == ("A",) and expand["B"] == ("B",)
    assert expand["C"] == ("C", "D")  # D is under B in the tree, but a C too
    # equivalent classes: each is a parameter type of the other
    parents, expand = build_type_hierarchy(["X", "Y"], lambda c: {"X", "Y"})
    assert parents == {"X": ROOT_TYPE, "Y": ROOT_TYPE} and expand == {"X": ("X", "Y"), "Y": ("Y", "X")}
