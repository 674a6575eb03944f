"""Grounding of inferred parameters against real world model content (the world model core with the project's
ontologies): the paper's pick, relations between parameters, stale blackboard values, missing parameters."""

import pytest
from skiros2_skill_test_lib.devices import goto, pick_fake

import skiros2_common.core.conditions as cond
from skiros2_common.core.abstract_skill import State
from skiros2_common.core.params import ParamHandler, ParamTypes
from skiros2_common.core.world_element import SELF, Element
from skiros2_skill.core.grounding import GroundingError, ground, stale_inferred


@pytest.fixture(autouse=True)
def _clear():
    del pick_fake.grounded[:]
    del goto.starts[:]


@pytest.fixture
def cell(wmi):
    """Two arms; arm1 has a full and an empty gripper, arm2 an empty one; two boxes with a starter each."""
    c = {}
    c["g_full"] = wmi.add("rparts:GripperEffector", "g_full", {"skiros:ContainerState": "Full"})
    c["g_empty"] = wmi.add("rparts:GripperEffector", "g_empty", {"skiros:ContainerState": "Empty"})
    c["g_other"] = wmi.add("rparts:GripperEffector", "g_other", {"skiros:ContainerState": "Empty"})
    c["arm1"] = wmi.add("rparts:ArmDevice", "arm1", relations=[("skiros:hasA", c["g_full"].id),
                                                               ("skiros:hasA", c["g_empty"].id)])
    c["arm2"] = wmi.add("rparts:ArmDevice", "arm2", relations=[("skiros:hasA", c["g_other"].id)])
    wmi.set_relation(wmi.robot.id, "skiros:hasA", c["arm1"].id)
    c["s1"] = wmi.add("skiros:Starter", "starter1")
    c["s2"] = wmi.add("skiros:Starter", "starter2")
    c["box1"] = wmi.add("skiros:LargeBox", "box1", relations=[("skiros:contain", c["s1"].id)])
    c["box2"] = wmi.add("skiros:LargeBox", "box2", relations=[("skiros:contain", c["s2"].id)])
    return c


def test_paper_pick_grounds_gripper_and_container_through_relations(build, wmi, cell):
    node = build.skill("Pick", "pick_fake", Arm=wmi.get_element(cell["arm1"].id), Object=wmi.get_element(cell["s2"].id))
    task = build.task(node)
    assert task.run() is State.Success, task.message
    assert pick_fake.grounded == [{"Arm": cell["arm1"].id, "Gripper": cell["g_empty"].id,
                                   "Container": cell["box2"].id, "Object": cell["s2"].id,
                                   "Robot": wmi.robot.id}]
    # the post condition held: the world model says the gripper holds the starter now
    assert wmi.get_relations(cell["g_empty"].id, "skiros:contain", cell["s2"].id)
    assert task.blackboard["Gripper"].value.id == cell["g_empty"].id


def test_pick_fails_when_no_gripper_fits(build, wmi, cell):
    wmi.set_property(cell["g_empty"].id, "skiros:ContainerState", "Full")
    node = build.skill("Pick", "pick_fake", Arm=wmi.get_element(cell["arm1"].id), Object=wmi.get_element(cell["s1"].id))
    task = build.task(node)
    assert task.run() is State.Failure
    assert node.progress_code == -1
    assert "Can't autoparametrize" in node.progress_msg and "Gripper" in node.progress_msg
    assert pick_fake.grounded == []


def test_pick_inside_a_compound_with_a_remap(build, wmi, cell):
    node = build.skill("PickCompound", "pick_compound", Arm=wmi.get_element(cell["arm2"].id),
                       Part=wmi.get_element(cell["s1"].id))
    task = build.task(node)
    assert task.run() is State.Success, task.message
    assert pick_fake.grounded[0]["Gripper"] == cell["g_other"].id
    assert pick_fake.grounded[0]["Container"] == cell["box1"].id
    assert pick_fake.grounded[0]["Object"] == cell["s1"].id


def test_second_pick_grounds_again_after_the_world_changed(build, wmi, cell):
    arm = wmi.get_element(cell["arm1"].id)
    first = build.skill("Pick", "pick_fake", Object=wmi.get_element(cell["s1"].id))
    second = build.skill("Pick", "pick_fake", Object=wmi.get_element(cell["s2"].id))
    seed = ParamHandler()
    seed.addParam("Arm", arm, ParamTypes.Required)
    wmi.set_property(cell["g_full"].id, "skiros:ContainerState", "Empty")
    task = build.task(first, second, blackboard=seed)
    # the first pick fills g_full (now empty and first); the second finds it full on the blackboard and
    # grounds the other gripper of the arm (the stale-value fix)
    assert task.run() is State.Success, task.message
    assert [g["Gripper"] for g in pick_fake.grounded] == [cell["g_full"].id, cell["g_empty"].id]
    assert [g["Container"] for g in pick_fake.grounded] == [cell["box1"].id, cell["box2"].id]


def test_stale_inferred_start_location_is_grounded_again(build, wmi):
    """Original issue #116: the second drive reuses the first one's StartLocation from the blackboard."""
    a, b, c = (wmi.add("skiros:Location", n) for n in "abc")
    wmi.set_relation(wmi.robot.id, "skiros:at", a.id)
    task = build.task(build.skill("Goto", "goto", Target=wmi.get_element(b.id)),
                      build.skill("Goto", "goto", Target=wmi.get_element(c.id)))
    assert task.run() is State.Success, task.message
    assert goto.starts == [a.id, b.id]
    assert wmi.get_relations(wmi.robot.id, "skiros:at", c.id)


def test_valid_blackboard_value_is_kept(build, wmi):
    a, b = wmi.add("skiros:Location", "a"), wmi.add("skiros:Location", "b")
    wmi.set_relation(wmi.robot.id, "skiros:at", a.id)
    wmi.set_relation(wmi.robot.id, "skiros:at", b.id)  # at both: the first grounding stays valid
    seed = ParamHandler()
    seed.addParam("Start", wmi.get_element(b.id), ParamTypes.Inferred)
    task = build.task(build.skill("Goto", "goto", Target=wmi.get_element(a.id)), blackboard=seed)
    assert task.run() is State.Success
    assert goto.starts == [b.id]  # not re-grounded to a


def test_robot_is_grounded_to_the_agent(build, wmi):
    task = build.task(build.scripted("a"))
    task.run()
    assert task.blackboard["Robot"].value.id == wmi.robot.id


def test_robot_from_the_blackboard_is_not_swapped(wmi):
    other = wmi.add("cora:Robot", "other_robot")
    place = wmi.add("skiros:Location", "p")
    wmi.set_relation(other.id, "skiros:at", place.id)
    params = ParamHandler()
    params.addParam("Robot", Element("sumo:Agent"), ParamTypes.Inferred)
    params.addParam("Start", Element("skiros:Location"), ParamTypes.Inferred)
    params.specify("Robot", wmi.get_element(wmi.robot.id))
    params.specify("Start", wmi.get_element(place.id))
    pre = [cond.ConditionRelation("RobotAt", "skiros:at", "Robot", "Start", True)]
    assert stale_inferred(params, pre, wmi) == ["Start"]
    params.specifyDefault("Start", wmi.get_element(place.id))  # Start pinned: only Robot could change
    assert stale_inferred(params, pre, wmi) == []


# --- ground() on its own -------------------------------------------------------------------------------------------
def test_ground_reports_missing_required_parameters(wmi):
    params = ParamHandler()
    params.addParam("Duration", float, ParamTypes.Required)
    params.addParam("Speed", float, ParamTypes.Required)
    params.addParam("Note", str, ParamTypes.Optional)
    with pytest.raises(GroundingError, match=r"Missing required parameter\(s\): Duration, Speed"):
        ground(params, [], wmi)


def test_ground_does_not_touch_optional_or_concrete_params(wmi):
    params = ParamHandler()
    params.addParam("Opt", Element("cora:Robot"), ParamTypes.Optional)
    params.addParam("Given", wmi.get_element(wmi.robot.id), ParamTypes.Required)
    assert ground(params, [], wmi) == []
    assert params["Opt"].value.id == ""
    assert wmi.calls.get("resolve_elements", 0) == 0


def test_ground_uses_property_constraints_and_keeps_templates_clean(wmi):
    wmi.add("skiros:DepthCamera", "busy", {"skiros:StateProperty": "Busy"})
    idle = wmi.add("skiros:DepthCamera", "idle", {"skiros:StateProperty": "Idle"})
    params = ParamHandler()
    params.addParam("Camera", Element("skiros:DepthCamera"), ParamTypes.Inferred)
    pre = [cond.ConditionProperty("Idle", "skiros:StateProperty", "Camera", "=", "Idle", True)]
    assert ground(params, pre, wmi) == ["Camera"]
    assert params["Camera"].value.id == idle.id
    params["Camera"].setDefault()
    assert not params["Camera"].value.hasProperty("skiros:StateProperty")  # the default template is untouched


def test_ground_relation_to_a_given_object_and_subclasses(wmi):
    product = wmi.add("skiros:Starter", "s")
    wmi.add("skiros:LargeBox", "empty_box")
    box = wmi.add("skiros:LargeBox", "full_box", relations=[("skiros:contain", product.id)])
    params = ParamHandler()
    params.addParam("Container", Element("skiros:Location"), ParamTypes.Inferred)
    params.addParam("Object", wmi.get_element(product.id), ParamTypes.Required)
    pre = [cond.ConditionRelation("In", "skiros:contain", "Container", "Object", True)]
    ground(params, pre, wmi)
    assert params["Container"].value.id == box.id


def test_ground_negative_relation(wmi):
    product = wmi.add("skiros:Starter", "s")
    wmi.add("skiros:LargeBox", "full_box", relations=[("skiros:contain", product.id)])
    empty = wmi.add("skiros:LargeBox", "empty_box")
    params = ParamHandler()
    params.addParam("Container", Element("skiros:LargeBox"), ParamTypes.Inferred)
    params.addParam("Object", wmi.get_element(product.id), ParamTypes.Required)
    pre = [cond.ConditionRelation("NotIn", "skiros:contain", "Container", "Object", False)]
    ground(params, pre, wmi)
    assert params["Container"].value.id == empty.id


def test_ground_element_param_without_template(wmi):
    params = ParamHandler()
    params.addParam("Thing", Element, ParamTypes.Inferred)
    with pytest.raises(GroundingError, match="Thing"):
        ground(params, [], wmi)


def test_ground_joint_relations_between_two_inferred_params(wmi):
    g1 = wmi.add("rparts:GripperEffector", "g1")
    g2 = wmi.add("rparts:GripperEffector", "g2")
    wmi.add("rparts:ArmDevice", "a1", relations=[("skiros:hasA", g1.id)])
    a2 = wmi.add("rparts:ArmDevice", "a2", relations=[("skiros:hasA", g2.id)])
    wmi.set_property(g1.id, "skiros:ContainerState", "Full")
    wmi.set_property(g2.id, "skiros:ContainerState", "Empty")
    params = ParamHandler()
    params.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Inferred)
    params.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Inferred)
    pre = [cond.ConditionRelation("Has", "skiros:hasA", "Arm", "Gripper", True),
           cond.ConditionProperty("Empty", "skiros:ContainerState", "Gripper", "=", "Empty", True)]
    assert ground(params, pre, wmi) == ["Arm", "Gripper"]
    assert (params["Arm"].value.id, params["Gripper"].value.id) == (a2.id, g2.id)
    template = Element("rparts:GripperEffector")
    template.addRelation("Arm", "skiros:hasA", SELF)
    assert params["Gripper"].defaults[0].getRelations() == []


# --- what nobody named is not touched: Required parameters left out ------------------------------------------------
def _product_in_boxes(wmi):
    a, b, c = (wmi.add("skiros:Starter", n) for n in ("a", "b", "c"))
    box1 = wmi.add("skiros:LargeBox", "box1", relations=[("skiros:contain", a.id), ("skiros:contain", b.id)])
    box2 = wmi.add("skiros:LargeBox", "box2", relations=[("skiros:contain", c.id)])
    return a, b, c, box1, box2


def _required_object(wmi, box):
    params = ParamHandler()
    params.addParam("Container", wmi.get_element(box.id), ParamTypes.Required)
    params.addParam("Object", Element("skiros:Product"), ParamTypes.Required)
    return params


IN_CONTAINER = [cond.ConditionRelation("In", "skiros:contain", "Container", "Object", True)]


def test_a_required_element_left_out_without_conditions_is_an_error_that_names_it(wmi):
    a, b, c, _, _ = _product_in_boxes(wmi)
    params = ParamHandler()
    params.addParam("Object", Element("skiros:Product"), ParamTypes.Required)
    with pytest.raises(GroundingError) as err:
        ground(params, [], wmi)
    text = str(err.value)
    assert text.startswith("Required parameter Object was not given and 3 elements fit it")
    assert all(e.id in text for e in (a, b, c)) and "no pre condition of the skill singles one out" in text
    assert params["Object"].value.id == ""  # untouched
    # one element of the type is not enough: no condition names the parameter
    only = ParamHandler()
    only.addParam("Box", Element("skiros:LargeBox"), ParamTypes.Required)
    wmi.remove_element(wmi.resolve_element(Element("skiros:LargeBox", "box2")).id)
    with pytest.raises(GroundingError, match="Required parameter Box was not given and 1 elements fit it"):
        ground(only, [], wmi)


def test_a_required_element_singled_out_by_the_conditions_is_grounded(wmi):
    _, _, c, _, box2 = _product_in_boxes(wmi)
    params = _required_object(wmi, box2)
    assert ground(params, IN_CONTAINER, wmi) == ["Object"]
    assert params["Object"].value.id == c.id
    # by a property: only one product is labelled red
    wmi.set_property(c.id, "skiros:Color", "red")
    params = ParamHandler()
    params.addParam("Object", Element("skiros:Product"), ParamTypes.Required)
    red = [cond.ConditionProperty("Red", "skiros:Color", "Object", "=", "red", True)]
    assert ground(params, red, wmi) == ["Object"] and params["Object"].value.id == c.id


def test_a_required_element_the_conditions_leave_open_is_an_error_that_names_the_candidates(wmi):
    a, b, _, box1, _ = _product_in_boxes(wmi)
    params = _required_object(wmi, box1)
    with pytest.raises(GroundingError) as err:
        ground(params, IN_CONTAINER, wmi)
    text = str(err.value)
    assert text.startswith(f"Required parameter Object was not given and 2 elements fit it ({a.id}, {b.id}); its "
                           "pre conditions do not single one out: give the skiros:Product it is about")
    assert params["Object"].value.id == ""


def test_a_required_element_that_nothing_fits_is_an_error(wmi):
    wmi.add("skiros:Starter", "elsewhere")
    wmi.add("skiros:LargeBox", "empty")
    params = _required_object(wmi, wmi.resolve_element(Element("skiros:LargeBox", "empty")))
    with pytest.raises(GroundingError, match="Can't autoparametrize params Object: no combination"):
        ground(params, IN_CONTAINER, wmi)
    params = ParamHandler()
    params.addParam("Object", Element("skiros:Product", "nothing_has_this_label"), ParamTypes.Required)
    with pytest.raises(GroundingError, match="Required parameter Object was not given, and no skiros:Product"):
        ground(params, [cond.ConditionHasProperty("Has", "skiros:Color", "Object", True)], wmi)


def test_inferred_elements_are_still_grounded_to_the_first_match_and_optional_ones_never(wmi):
    a, _, _, box1, _ = _product_in_boxes(wmi)
    params = ParamHandler()
    params.addParam("Container", wmi.get_element(box1.id), ParamTypes.Required)
    params.addParam("Object", Element("skiros:Product"), ParamTypes.Inferred)
    params.addParam("Spare", Element("skiros:Product"), ParamTypes.Optional)
    assert ground(params, IN_CONTAINER, wmi) == ["Object"]
    assert params["Object"].value.id == a.id and params["Spare"].value.id == ""


def test_a_task_with_a_required_element_left_out_fails_before_the_skill_starts(build, wmi):
    wmi.add("skiros:Location", "x")
    wmi.add("skiros:Location", "y")
    node = build.skill("Goto", "goto")
    task = build.task(node)
    assert task.run() is State.Failure
    assert node.progress_code == -1 and node.progress_msg.startswith("Required parameter Target was not given")
    assert goto.starts == []


def test_a_required_element_given_as_a_kind_is_grounded_like_an_inferred_one(wmi):
    """A plan's step may ask for any skiros:Starter where the skill takes a skiros:Product: that was named."""
    a, b, _, box1, _ = _product_in_boxes(wmi)
    declared = {"Object": Element("skiros:Product")}
    params = _required_object(wmi, box1)
    params["Object"].setValues([Element("skiros:Starter")])
    assert ground(params, IN_CONTAINER, wmi, declared=declared) == ["Object"]
    assert params["Object"].value.id == a.id
    params = _required_object(wmi, box1)  # the declared template itself: left out
    with pytest.raises(GroundingError, match="Required parameter Object was not given and 2 elements fit it"):
        ground(params, IN_CONTAINER, wmi, declared=declared)


def test_a_task_grounds_a_required_element_given_by_label_and_refuses_one_left_out(build, wmi):
    wmi.add("skiros:Location", "x")
    y = wmi.add("skiros:Location", "y")
    wmi.set_relation(wmi.robot.id, "skiros:at", wmi.resolve_element(Element("skiros:Location", "x")).id)
    node = build.skill("Goto", "goto", Target=Element("skiros:Location", "y"))
    assert build.task(node).run() is State.Success
    assert node.params["Target"].value.id == y.id and wmi.get_relations(wmi.robot.id, "skiros:at", y.id)
