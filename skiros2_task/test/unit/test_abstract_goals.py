"""Abstract goals (template individuals as goal objects, reference §6.2) and computed facts in the initial state:
``skiros:hasTemplate`` relations and relations a reasoner computes."""

import pytest
from task_test_world import Scene

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.discrete_reasoner import DiscreteReasoner
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_task.core.domain import generate_domain
from skiros2_task.core.goals import GoalError
from skiros2_task.core.pddl import Literal
from skiros2_task.core.plan_to_task import plan_to_task
from skiros2_task.core.planner import PyperplanPlanner
from skiros2_task.core.problem import generate_problem


def _starters(scene, where, n, template="skiros:starter"):
    out = []
    for i in range(n):
        e = Element("skiros:Starter", f"starter{len(scene.products) + i}")
        e.addRelation(where.id, "skiros:contain", "-1")
        e.addRelation("-1", "skiros:hasTemplate", template)
        out.append(scene.wmi.add_element(e))
    return out


def test_a_template_in_the_goal_stands_for_an_element_of_its_kind_grounded_when_the_step_runs():
    scene = Scene(n_products=0)
    starters = _starters(scene, scene.table, 2)
    pdomain = generate_domain(scene.wmi)
    task = generate_problem(scene.wmi, pdomain, f"(skiros:contain {scene.box.id} skiros:starter)")
    assert task.problem.objects["skiros:starter"] == "skiros:Starter"
    # hasTemplate: the template has the relations of its elements
    assert Literal("skiros:contain", (scene.table.id, "skiros:starter")) in task.problem.init
    assert task.problem.goal == [Literal("skiros:contain", (scene.box.id, "skiros:starter"))]
    plan = PyperplanPlanner().plan(task)
    assert [s.action for s in plan] == ["pick", "drive", "place"]
    tree, _json = plan_to_task(plan, task, scene.skills)
    obj = tree.children[0].ph["Object"].value
    assert obj.type == "skiros:Starter" and obj.id == "" and obj.getIdNumber() < 0  # abstract: grounded later
    assert tree.children[0].ph["Container"].value.id == scene.table.id
    # a forall over the class ranges over the elements, not over the template
    task = generate_problem(scene.wmi, pdomain, "(forall (?x - skiros:Starter) (skiros:contain "
                                                f"{scene.box.id} ?x)), (skiros:contain {scene.box.id} skiros:starter)")
    assert {lit.args[1] for lit in task.problem.goal} == {s.id for s in starters} | {"skiros:starter"}


def test_a_template_without_elements_in_reach_is_unsolvable_not_an_error():
    from skiros2_task.core.planner import PlanningError

    scene = Scene(n_products=0)
    task = generate_problem(scene.wmi, generate_domain(scene.wmi), f"(skiros:contain {scene.box.id} skiros:starter)")
    assert not any("skiros:starter" in lit.args for lit in task.problem.init if lit.predicate == "skiros:contain")
    with pytest.raises(PlanningError) as info:
        PyperplanPlanner().plan(task)
    assert info.value.reason == "unsolvable"


@pytest.mark.parametrize("goal, message", [
    ("(skiros:contain {box} skiros:no_such_template)",
     "'skiros:no_such_template' is neither a world-model element nor a template individual"),
    ("(skiros:contain {box} skiros:Product-999999)", "no element 'skiros:Product-999999'"),
    ("(skiros:inside {box} skiros:starter)", "unknown predicate 'skiros:inside'"),
])
def test_a_goal_naming_an_unknown_element_predicate_or_template_says_which(goal, message):
    scene = Scene(n_products=1)
    with pytest.raises(GoalError, match=message):
        generate_problem(scene.wmi, generate_domain(scene.wmi), goal.format(box=scene.box.id))


class NearReasoner(DiscreteReasoner):
    """Computes ``skiros:near`` from ``skiros:PositionX`` (within 1 m); stores nothing."""

    def getAssociatedRelations(self):
        return ["skiros:near"]

    def computeRelations(self, sub, obj, with_metrics=False):
        def x(e):
            return e.getProperty("skiros:PositionX").value if e.hasProperty("skiros:PositionX", not_none=True) else None

        if x(sub) is None or x(obj) is None:
            return []
        return ["skiros:near"] if abs(x(sub) - x(obj)) <= 1.0 else []

    def hasData(self, element, get_code):
        return False

    def getData(self, element, get_code):
        return None

    def setData(self, element, data, set_code):
        return False


class Wave(SkillDescription):
    """Wave at an Object near the robot (a relation only the reasoner knows)."""

    def createDescription(self):
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Required)
        self.addPreCondition(self.getRelationCond("RobotNear", "skiros:near", "Robot", "Object", True))
        self.addPostCondition(self.getPropCond("Greeted", "skiros:StateProperty", "Object", "=", "Greeted", True))


def test_relations_a_reasoner_computes_are_part_of_the_initial_state():
    scene = Scene(n_products=2, skills=(), reasoners=[NearReasoner()])
    w = scene.wmi
    for element, x in ((scene.robot, 0.0), (scene.products[0], 0.5), (scene.products[1], 5.0)):
        e = w.get_element(element.id)
        e.setProperty("skiros:PositionX", x)
        w.update_element(e)
    w.register_skill(scene.robot, Wave(), "wave")
    pdomain = generate_domain(w)
    assert pdomain.sources["skiros:near"].kind == "relation"
    near, far = scene.products
    task = generate_problem(w, pdomain, f"(Greeted {near.id})")
    assert Literal("skiros:near", (scene.robot.id, near.id)) in task.problem.init
    assert Literal("skiros:near", (scene.robot.id, far.id)) not in task.problem.init
    assert w.calls.get("compute_relations", 0) > 0  # computed, not read from stored relations
    assert [s.action for s in PyperplanPlanner().plan(task)] == ["wave"]
    from skiros2_task.core.planner import PlanningError

    with pytest.raises(PlanningError, match="No plan"):
        PyperplanPlanner().plan(generate_problem(w, pdomain, f"(Greeted {far.id})"))
