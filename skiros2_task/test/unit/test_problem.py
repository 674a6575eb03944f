"""Problem generation from a real scene in the in-process world model."""

import pytest
import task_test_skills
from task_test_world import Scene

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_task.core.domain import generate_domain
from skiros2_task.core.goals import GoalError
from skiros2_task.core.pddl import Literal
from skiros2_task.core.planner import PyperplanPlanner
from skiros2_task.core.problem import generate_problem


def _goal(scene, *products):
    return ", ".join(f"(skiros:contain {scene.box.id} {p.id})" for p in products)


def test_objects_and_initial_state_come_from_the_scene(scene):
    task = generate_problem(scene.wmi, generate_domain(scene.wmi), _goal(scene, scene.products[0]))
    p0, p1 = (p.id for p in scene.products)
    robot, arm, gripper, table, box = (e.id for e in (scene.robot, scene.arm, scene.gripper, scene.table, scene.box))
    assert task.problem.objects == {table: "skiros:Location", box: "skiros:LargeBox", robot: "cora:Robot",
                                    arm: "rparts:ArmDevice", gripper: "rparts:GripperEffector",
                                    p0: "skiros:Product", p1: "skiros:Product"}
    assert set(task.elements) == set(task.problem.objects) and task.elements[box].label == "box"
    init = set(task.problem.init)
    assert {Literal("skiros:at", (robot, table)), Literal("skiros:hasA", (robot, arm)),
            Literal("skiros:hasA", (arm, gripper)), Literal("skiros:contain", (table, p0)),
            Literal("skiros:contain", (table, p1)), Literal("Empty", (gripper,)), Literal("Idle", (arm,)),
            Literal("skiros:FrameId", (table,)), Literal("skiros:FrameId", (box,))} <= init
    # the scene root contains everything, but it is not an object of the problem
    assert not any("skiros:Scene-0" in lit.args for lit in init)
    # complements of the compiled negative preconditions: the robot is not at the box, the gripper not non-empty
    assert task.complements == {"skiros:at": "not-skiros:at", "Empty": "not-Empty"}
    assert Literal("not-skiros:at", (robot, box)) in init and Literal("not-skiros:at", (robot, table)) not in init
    assert not any(lit.predicate == "not-Empty" for lit in init)
    assert task.problem.goal == [Literal("skiros:contain", (box, p0))]
    assert task.action_keys("drive") == ["StartLocation", "TargetLocation", "Robot"]


def test_relations_through_sub_properties_are_facts():
    scene = Scene(n_products=1)
    onto = scene.wmi.ontology
    onto.add_triples([("skiros:tightlyContains", "rdf:type", "owl:ObjectProperty"),
                      ("skiros:tightlyContains", "rdfs:subPropertyOf", "skiros:contain")])
    extra = scene.wmi.add("skiros:Product", "product_x")
    scene.wmi.set_relation(scene.box.id, "skiros:tightlyContains", extra.id)
    task = generate_problem(scene.wmi, generate_domain(scene.wmi), _goal(scene, scene.products[0]))
    assert Literal("skiros:contain", (scene.box.id, extra.id)) in task.problem.init


def test_forall_and_not_goals():
    scene = Scene(n_products=3)
    pd = generate_domain(scene.wmi)
    task = generate_problem(scene.wmi, pd, f"(forall (?x - skiros:Product) (skiros:contain {scene.box.id} ?x)),"
                                           f"(not (skiros:at {scene.robot.id} {scene.table.id}))")
    assert task.problem.goal == [Literal("skiros:contain", (scene.box.id, p.id)) for p in scene.products] + [
        Literal("not-skiros:at", (scene.robot.id, scene.table.id))]
    # a forall over a class without instances is true
    task = generate_problem(scene.wmi, pd, "(forall (?x - skiros:Starter) (skiros:contain skiros:LargeBox-2 ?x))")
    assert task.problem.goal == []
    # a negated goal on a predicate no precondition negates gets its complement too
    task = generate_problem(scene.wmi, pd, f"(not (skiros:contain {scene.table.id} {scene.products[0].id}))")
    assert task.complements["skiros:contain"] == "not-skiros:contain"
    assert task.problem.goal == [Literal("not-skiros:contain", (scene.table.id, scene.products[0].id))]


def test_goal_errors_name_the_goal(scene):
    pd = generate_domain(scene.wmi)
    box, p0 = scene.box.id, scene.products[0].id
    with pytest.raises(GoalError, match="unknown predicate 'skiros:holds'.*skiros:contain"):
        generate_problem(scene.wmi, pd, f"(skiros:holds {box} {p0})")
    with pytest.raises(GoalError, match="no element 'skiros:Product-999999'"):
        generate_problem(scene.wmi, pd, f"(skiros:contain {box} skiros:Product-999999)")
    with pytest.raises(GoalError, match="'skiros:nothing' is neither a world-model element nor a template"):
        generate_problem(scene.wmi, pd, f"(skiros:contain {box} skiros:nothing)")
    with pytest.raises(GoalError, match="Empty takes 1 argument"):
        generate_problem(scene.wmi, pd, f"(Empty {box} {p0})")
    with pytest.raises(GoalError, match="forall over skiros:NoSuchClass"):
        generate_problem(scene.wmi, pd, f"(forall (?x - skiros:NoSuchClass) (skiros:contain {box} ?x))")
    with pytest.raises(GoalError, match="unbalanced"):
        generate_problem(scene.wmi, pd, f"(skiros:contain {box} {p0}")
    # predicate names are matched case-insensitively (the original's plans are lower case)
    task = generate_problem(scene.wmi, pd, f"(SKIROS:CONTAIN {box} {p0})")
    assert task.problem.goal == [Literal("skiros:contain", (box, p0))]


def test_only_the_robots_that_have_a_skill_can_run_it():
    scene = Scene(skills=("drive", "pick", "place"))
    other = scene.wmi.add("cora:Robot", "skiros:other_robot", {"skiros:SkillMgr": "other_robot"},
                          [("skiros:at", scene.box.id)])
    scene.wmi.register_skill(other, task_test_skills.Drive(), "drive", manager="/other_robot")
    task = generate_problem(scene.wmi, generate_domain(scene.wmi), _goal(scene, scene.products[0]))
    facts = {lit for lit in task.problem.init if lit.predicate.startswith("has-skill-")}
    assert facts == {Literal("has-skill-drive", (scene.robot.id,)), Literal("has-skill-drive", (other.id,)),
                     Literal("has-skill-pick", (scene.robot.id,)), Literal("has-skill-place", (scene.robot.id,))}
    plan = PyperplanPlanner().plan(task)
    assert {step.args[-1] for step in plan if step.action != "drive"} == {scene.robot.id}


class Equip(SkillDescription):
    """An abstract relation condition: the ontology lets a robot have a device (cora:Robot hasA some Device)."""

    def createDescription(self):
        self.addParam("Device", Element("rparts:ArmDevice"), ParamTypes.Required)
        self.addPreCondition(self.getAbstractRelationCond("CanHave", "skiros:hasA", "Robot", "Device", True))
        self.addPostCondition(self.getPropCond("Equipped", "skiros:StateProperty", "Device", "=", "Idle", True))


def test_abstract_relations_come_from_the_ontologys_class_restrictions():
    scene = Scene(skills=())
    scene.wmi.register_skill(scene.robot, Equip(), "equip")
    pd = generate_domain(scene.wmi)
    assert pd.sources["skiros:hasA"].kind == "abstract_relation"
    task = generate_problem(scene.wmi, pd, f"(Idle {scene.arm.id})")
    assert Literal("skiros:hasA", (scene.robot.id, scene.arm.id)) in task.problem.init
