"""The task planner tests' world: an in-process world model (the real world model, as the skill engine tests use
it) with skills registered the way the skill manager registers them, and pick-and-place scenes.
``skiros2_skill/test/lib`` must be on ``sys.path`` (the tests' conftest puts it there).
"""

import local_wmi
import task_test_skills

from skiros2_common.core.world_element import SELF
from skiros2_skill.ros.utils import SkillHolder


class TaskWorldModel(local_wmi.LocalWorldModelInterface):
    """``LocalWorldModelInterface`` (a world model of its own: the skill classes added to it do not leak into
    other tests) whose relations of test reasoners are computed, as WorldModelInterface does with loaded ones."""

    def __init__(self, reasoners=()):
        super().__init__()
        self.reasoners = {rel: r for r in reasoners for rel in r.getAssociatedRelations()}

    def get_reasoner(self, name):
        """The reasoner that computes the relation ``name`` (as WorldModelInterface.get_reasoner)."""
        if name not in self.reasoners:
            raise KeyError(f"No loaded reasoner is or owns '{name}'")
        return self.reasoners[name]

    def get_relations(self, subj, pred, obj):
        """As WorldModelInterface: a relation a reasoner owns is computed when both ends are given."""
        reasoner = self.reasoners.get(pred)
        if reasoner is not None and subj and obj and SELF not in (subj, obj):
            self._count_call("compute_relations")
            s, o = self.get_element(subj), self.get_element(obj)
            return [{"src": subj, "type": pred, "dst": obj}] if pred in reasoner.computeRelations(s, o) else []
        return super().get_relations(subj, pred, obj)

    def register_skill(self, robot, description, label, manager="/test_robot"):
        """Registers a skill of ``robot`` as ``SkillManager.add_skill`` does; returns its SkillHolder."""
        self.add_class("skiros:TaskTestSkills", "skiros:Skill")
        self.add_class(description.type, "skiros:TaskTestSkills")
        description.label = label
        e = description.toElement()
        e.addRelation(robot.id, "skiros:hasSkill", SELF)
        self.add_element(e)
        return SkillHolder(manager, description.type, label, description.params)


class Scene:
    """A pick-and-place scene: a robot with an arm and a gripper at a table, a box and locations, products.

    Attributes: ``wmi``, ``robot``, ``arm``, ``gripper``, ``table``, ``box``, ``locations`` (all),
    ``products``, ``skills`` (label -> SkillHolder).
    """

    def __init__(self, n_products=2, n_locations=0, skills=("drive", "pick", "place"), reasoners=()):
        w = self.wmi = TaskWorldModel(reasoners)
        self.table = w.add("skiros:Location", "table", {"skiros:FrameId": "table"})
        self.box = w.add("skiros:LargeBox", "box", {"skiros:FrameId": "box"})
        self.locations = [self.table, self.box] + [
            w.add("skiros:Location", f"spot{i}", {"skiros:FrameId": f"spot{i}"}) for i in range(n_locations)]
        self.robot = w.add("cora:Robot", "skiros:test_robot", {"skiros:SkillMgr": "test_robot"},
                           [("skiros:at", self.table.id)])
        self.arm = w.add("rparts:ArmDevice", "arm", {"skiros:StateProperty": "Idle"})
        self.gripper = w.add("rparts:GripperEffector", "gripper", {"skiros:ContainerState": "Empty"})
        w.set_relation(self.robot.id, "skiros:hasA", self.arm.id)
        w.set_relation(self.arm.id, "skiros:hasA", self.gripper.id)
        self.products = []
        spots = [self.table] + self.locations[2:]
        for i in range(n_products):  # spread over the table and the extra locations (none in the box)
            where = spots[i % len(spots)]
            self.products.append(w.add("skiros:Product", f"product{i}", {"skiros:Weight": 1.0}))
            w.set_relation(where.id, "skiros:contain", self.products[-1].id)
        self.skills = {}
        descriptions = {"drive": task_test_skills.Drive, "pick": task_test_skills.Pick,
                        "place": task_test_skills.Place, "wait": task_test_skills.Wait,
                        "inspect": task_test_skills.Inspect}
        for label in skills:
            self.skills[label] = w.register_skill(self.robot, descriptions[label](), label)


def huge_grounding(n=60):
    """A planning task whose grounding exhausts any small memory cap: an action with four parameters of one type
    and no static precondition (n**4 ground operators)."""
    from skiros2_task.core.pddl import ROOT_TYPE, Action, Domain, Literal, Parameter, Predicate, Problem
    from skiros2_task.core.problem import PlanningTask

    domain = Domain("huge", types={"T": ROOT_TYPE})
    domain.add_predicate(Predicate("p", (("T",),)))
    domain.add_predicate(Predicate("q", (("T",), ("T",), ("T",))))
    domain.add_action(Action("a", tuple(Parameter(k, ("T",)) for k in "WXYZ"), [Literal("p", ("W",))],
                             [Literal("p", ("W",), False), Literal("q", ("X", "Y", "Z"))]))
    objects = {f"o{i}": "T" for i in range(n)}
    return PlanningTask(domain, Problem("p01", objects, [Literal("p", (o,)) for o in objects],
                                        [Literal("q", ("o1", "o2", "o3"))]))
