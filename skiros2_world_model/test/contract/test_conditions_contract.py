"""Every condition class (skiros2_common.core.conditions, reference §3.5) evaluated against a real world model,
in-process and through the server (see conftest.py): the answers come from the store, not from canned replies."""

import pytest

import skiros2_common.core.conditions as cond
from skiros2_common.core.params import ParamHandler, ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_world_model.core.world_model_abstract_interface import WmException

ROOT = "skiros:Scene-0"


class Kind:
    """A class of its own per test run (so the abstract, ontology-wide conditions see only this test's elements)."""

    count = 0

    @classmethod
    def new(cls, wmi, parent):
        cls.count += 1
        name = f"skiros:ContractKind{cls.count}x{id(wmi) % 9973}"
        assert wmi.add_class(name, parent)
        return name


@pytest.fixture
def scene(wmi):
    """A box (of a class of its own) containing a cup (of a class of its own); a second, empty box."""
    box_t, cup_t = Kind.new(wmi, "skiros:Location"), Kind.new(wmi, "skiros:Product")
    box = Element(box_t, "box")
    box.addRelation(ROOT, "skiros:contain", "-1")
    wmi.add_element(box)
    cup = Element(cup_t, "cup")
    cup.setProperty("skiros:Weight", 2.0)
    cup.setProperty("skiros:ContainerState", "Empty")
    cup.addRelation(box.id, "skiros:contain", "-1")
    wmi.add_element(cup)
    empty = Element(box_t, "empty box")
    empty.addRelation(ROOT, "skiros:contain", "-1")
    wmi.add_element(empty)
    return wmi, box, cup, empty, box_t, cup_t


def params(**values):
    ph = ParamHandler()
    for key, value in values.items():
        ph.addParam(key, value, ParamTypes.Required)
    return ph


# --- relations: concrete and abstract ends, sub-properties ------------------------------------------------------

@pytest.mark.parametrize("predicate", ["skiros:contain", "skiros:spatiallyRelated", "skiros:sceneProperty"])
def test_relation_between_concrete_elements_follows_sub_properties(scene, predicate):
    wmi, box, cup, empty, *_ = scene
    holds = cond.ConditionRelation("C", predicate, "S", "O", True)
    assert holds.evaluate(params(S=box, O=cup), wmi)
    assert not holds.evaluate(params(S=empty, O=cup), wmi)
    assert cond.ConditionRelation("C", predicate, "S", "O", False).evaluate(params(S=empty, O=cup), wmi)


@pytest.mark.parametrize("predicate", ["skiros:contain", "skiros:spatiallyRelated", "skiros:sceneProperty"])
@pytest.mark.parametrize("abstract_end", ["subject", "object", "both"])
def test_relation_with_an_abstract_end_follows_sub_properties_too(scene, predicate, abstract_end):
    """The bug of issue 13: skiros:contain holding, a spatiallyRelated condition on an abstract end was False."""
    wmi, box, cup, empty, box_t, cup_t = scene
    s = Element(box_t) if abstract_end in ("subject", "both") else box
    o = Element(cup_t) if abstract_end in ("object", "both") else cup
    assert cond.ConditionRelation("C", predicate, "S", "O", True).evaluate(params(S=s, O=o), wmi)
    assert not cond.ConditionRelation("C", predicate, "S", "O", False).evaluate(params(S=s, O=o), wmi)
    # the reverse direction holds for no element of these types
    assert not cond.ConditionRelation("C", predicate, "S", "O", True).evaluate(params(S=o, O=s), wmi)


def test_relation_setTrue_and_revert_change_the_world_model(scene):
    wmi, box, cup, empty, *_ = scene
    c = cond.ConditionRelation("C", "skiros:contain", "S", "O", True)
    ph = params(S=empty, O=cup)
    c.setTrue(ph, wmi)
    assert wmi.get_relations(empty.id, "skiros:contain", cup.id) and c.evaluate(ph, wmi)
    c.revert(ph, wmi)
    assert not wmi.get_relations(empty.id, "skiros:contain", cup.id) and not c.evaluate(ph, wmi)


def test_abstract_relation_on_the_ontology(wmi):
    """Allowed by a class restriction (skiros.owl: cora:Robot hasA some sumo:Device), for sub-classes on either
    side (a sub-class of the robot, rparts:ArmDevice below sumo:Device), and not for unrelated classes."""
    robot_t = Kind.new(wmi, "cora:Robot")
    ph = params(Robot=Element(robot_t), Arm=Element("rparts:ArmDevice"), Box=Element("skiros:Location"))
    allowed = cond.AbstractConditionRelation("A", "skiros:hasA", "Robot", "Arm", True)
    assert allowed.evaluate(ph, wmi)
    assert not cond.AbstractConditionRelation("A", "skiros:hasA", "Robot", "Arm", False).evaluate(ph, wmi)
    assert not cond.AbstractConditionRelation("A", "skiros:hasA", "Box", "Arm", True).evaluate(ph, wmi)
    assert not cond.AbstractConditionRelation("A", "skiros:contain", "Robot", "Arm", True).evaluate(ph, wmi)


# --- properties --------------------------------------------------------------------------------------------

def test_property_conditions_on_stored_elements(scene):
    wmi, box, cup, *_ = scene
    stored = wmi.get_element(cup.id)
    ph = params(X=stored)
    assert cond.ConditionProperty("P", "skiros:ContainerState", "X", "=", "Empty", True).evaluate(ph, wmi)
    assert not cond.ConditionProperty("P", "skiros:ContainerState", "X", "=", "Full", True).evaluate(ph, wmi)
    assert cond.ConditionProperty("P", "skiros:Weight", "X", ">", 1.5, True).evaluate(ph, wmi)
    assert not cond.ConditionProperty("P", "skiros:Weight", "X", "<", 1.5, True).evaluate(ph, wmi)
    assert cond.ConditionHasProperty("H", "skiros:Weight", "X", True).evaluate(ph, wmi)
    assert cond.ConditionHasProperty("H", "skiros:SizeX", "X", False).evaluate(ph, wmi)


def test_property_setTrue_writes_the_world_model(scene):
    wmi, box, cup, *_ = scene
    c = cond.ConditionProperty("P", "skiros:ContainerState", "X", "=", "Full", True)
    ph = params(X=wmi.get_element(cup.id))
    c.setTrue(ph, wmi)
    assert wmi.get_element(cup.id).getProperty("skiros:ContainerState").value == "Full"
    assert c.evaluate(params(X=wmi.get_element(cup.id)), wmi)


# --- type, specification, generation, or --------------------------------------------------------------------

def test_on_type_uses_the_world_models_class_hierarchy(scene):
    wmi, box, cup, empty, box_t, cup_t = scene
    ph = params(X=wmi.get_element(cup.id), Y=wmi.get_element(box.id))
    assert cond.ConditionOnType("T", "X", "skiros:Product").evaluate(ph, wmi)       # a sub-class of Product
    assert cond.ConditionOnType("T", "X", cup_t).evaluate(ph, wmi)
    assert not cond.ConditionOnType("T", "Y", "skiros:Product").evaluate(ph, wmi)


def test_is_specified_and_generate(scene):
    wmi, box, cup, *_ = scene
    ph = params(Known=cup, New=Element("skiros:Product"))
    for cls in (cond.ConditionIsSpecified, cond.ConditionGenerate):
        assert cls("S", "Known", True).evaluate(ph, wmi) and not cls("S", "New", True).evaluate(ph, wmi)
    g = cond.ConditionGenerate("G", "New", True)
    g.setTrue(ph, wmi)  # simulation: an element is made in the world model
    made = ph.getParamValue("New")
    assert made.id and wmi.get_element(made.id)
    cond.ConditionGenerate("G", "New", False).setTrue(ph, wmi)  # ... and consumed
    with pytest.raises(WmException):
        wmi.get_element(made.id)


def test_or_of_conditions_on_the_world_model(scene):
    wmi, box, cup, empty, *_ = scene
    ph = params(S=box, E=empty, O=cup)
    yes = cond.ConditionRelation("Y", "skiros:contain", "S", "O", True)
    no = cond.ConditionRelation("N", "skiros:contain", "E", "O", True)
    assert cond.ConditionOr(True).addCondition(no).addCondition(yes).evaluate(ph, wmi)
    assert not cond.ConditionOr(True).addCondition(no).evaluate(ph, wmi)
