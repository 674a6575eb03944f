"""Conditions (reference §3.5) on parameters alone: evaluate (where no world model is asked), setDesiredState,
remap, keys, equality, export. Conditions that ask the world model are tested against real world models, in-process
and through the server: skiros2_world_model/test/contract/test_conditions_contract.py."""

import pytest

import skiros2_common.core.conditions as cond
from skiros2_common.core.params import ParamHandler, ParamTypes
from skiros2_common.core.world_element import Element

LOC = "skiros:Location-1"
OBJ = "skiros:Product-2"


def concrete(eid, etype=None):
    return Element(etype or eid.rpartition("-")[0], "", eid)


@pytest.fixture
def ph():
    """Container and Object concrete, Target and Thing abstract, Opt an abstract Optional param."""
    h = ParamHandler()
    h.addParam("Container", concrete(LOC), ParamTypes.Required)
    h.addParam("Object", concrete(OBJ), ParamTypes.Required)
    h.addParam("Target", Element("skiros:Location"), ParamTypes.Inferred)
    h.addParam("Thing", Element("skiros:Product"), ParamTypes.Inferred)
    h.addParam("Opt", Element("skiros:Product"), ParamTypes.Optional)
    return h


def rels(element):
    return [(r["src"], r["type"], r["dst"], r["state"], r["abstract"]) for r in element.getRelations()]


# --- ConditionRelation ----------------------------------------------------------------------------


def test_relation_missing_param_is_false(ph, fake_wmi, errors):
    c = cond.ConditionRelation("C", "skiros:contain", "Container", "Nope", True)
    assert c.evaluate(ph, fake_wmi()) is False
    assert errors()


def test_relation_setDesiredState_subject_abstract(ph):
    cp = ParamHandler(ph.getCopy())
    cond.ConditionRelation("C", "skiros:contain", "Target", "Thing", True).setDesiredState(cp)
    assert rels(cp["Target"].value) == [("-1", "skiros:contain", "Thing", True, False)]
    assert rels(cp["Thing"].value) == []      # elif: only the subject gets it


def test_relation_setDesiredState_object_abstract(ph):
    cond.ConditionRelation("C", "skiros:contain", "Container", "Thing", False).setDesiredState(ph)
    assert rels(ph["Thing"].value) == [("Container", "skiros:contain", "-1", False, False)]
    assert rels(ph["Container"].value) == []


def test_relation_setDesiredState_both_concrete_changes_nothing(ph):
    cond.ConditionRelation("C", "skiros:contain", "Container", "Object", True).setDesiredState(ph)
    assert rels(ph["Container"].value) == [] and rels(ph["Object"].value) == []


def test_relation_keys_remap_description_and_export(ph, fake_wmi):
    c = cond.ConditionRelation("Contains", "skiros:contain", "Container", "Object", True)
    assert c.getKeys() == ["Container", "Object"]
    assert c.getDescription() == "[Contains] Container-skiros:contain-Object (True)"
    c.evaluate(ph, fake_wmi())
    assert c.getDescription() == f"[Contains] {LOC}-skiros:contain-{OBJ} (True)"
    c.remap("Object", "Item")
    c.remap("Unrelated", "X")
    assert c.getKeys() == ["Container", "Item"]
    e = c.toElement()
    assert e.type == "skiros:ConditionRelation" and e.label == "Contains"
    assert e.getProperty("skiros:hasSubject").value == "Container"
    assert e.getProperty("skiros:hasObject").value == "Item"
    assert e.getProperty("skiros:appliedOnType").value == "skiros:contain"
    assert e.getProperty("skiros:desiredState").value is True


def test_relation_isEqual_hasConflict():
    a = cond.ConditionRelation("A", "skiros:contain", "X", "Y", True)
    assert a.isEqual(cond.ConditionRelation("Other label", "skiros:contain", "X", "Y", True))
    assert not a.hasConflict(cond.ConditionRelation("B", "skiros:contain", "X", "Y", True))
    assert a.hasConflict(cond.ConditionRelation("B", "skiros:contain", "X", "Y", False))
    assert not a.isEqual(cond.ConditionRelation("B", "skiros:contain", "Y", "X", True))
    assert not a.isEqual(cond.ConditionRelation("B", "skiros:hasA", "X", "Y", True))
    assert not a.isEqual(cond.AbstractConditionRelation("B", "skiros:contain", "X", "Y", True))
    assert not a.hasConflict(cond.AbstractConditionRelation("B", "skiros:contain", "X", "Y", False))


# --- AbstractConditionRelation --------------------------------------------------------------------


def test_abstract_relation_setDesiredState_flags_both_abstract_sides(ph):
    cond.AbstractConditionRelation("C", "skiros:contain", "Target", "Thing", True).setDesiredState(ph)
    assert rels(ph["Target"].value) == [("-1", "skiros:contain", "Thing", True, True)]
    assert rels(ph["Thing"].value) == [("Target", "skiros:contain", "-1", True, True)]


def test_abstract_relation_equality_and_export():
    a = cond.AbstractConditionRelation("A", "skiros:contain", "X", "Y", True)
    assert a.isEqual(cond.AbstractConditionRelation("B", "skiros:contain", "X", "Y", True))
    assert a.hasConflict(cond.AbstractConditionRelation("B", "skiros:contain", "X", "Y", False))
    assert not a.isEqual(cond.ConditionRelation("B", "skiros:contain", "X", "Y", True))
    e = a.toElement()
    assert e.type == "skiros:AbstractConditionRelation"
    assert {p.key for p in e.properties} == {"skiros:hasSubject", "skiros:hasObject", "skiros:appliedOnType",
                                             "skiros:desiredState"}


# --- ConditionProperty ----------------------------------------------------------------------------
@pytest.fixture
def gripper():
    h = ParamHandler()
    g = concrete("rparts:GripperEffector-3")
    g.setProperty("skiros:StateProperty", ["Idle", "Ready"])
    g.setProperty("skiros:Width", 0.05)
    h.addParam("Gripper", g, ParamTypes.Required)
    h.addParam("Template", Element("rparts:GripperEffector"), ParamTypes.Inferred)
    return h


@pytest.mark.parametrize("value,desired,expected", [("Idle", True, True), ("Ready", True, True),
                                                    ("Busy", True, False), ("Idle", False, False),
                                                    ("Busy", False, True)])
def test_property_equal_operator(gripper, fake_wmi, value, desired, expected):
    c = cond.ConditionProperty("S", "skiros:StateProperty", "Gripper", "=", value, desired)
    assert c.evaluate(gripper, fake_wmi()) is expected


@pytest.mark.parametrize("op,value,desired,expected", [
    (">", 0.01, True, True), (">", 0.05, True, False), (">", 0.05, False, True),
    ("<", 0.1, True, True), ("<", 0.05, True, False),
    (">=", 0.05, True, True), (">=", 0.06, True, False), ("<=", 0.05, True, True), ("<=", 0.04, False, True),
])
def test_property_comparisons_on_first_value(gripper, fake_wmi, op, value, desired, expected):
    c = cond.ConditionProperty("W", "skiros:Width", "Gripper", op, value, desired)
    assert c.evaluate(gripper, fake_wmi()) is expected


@pytest.mark.parametrize("desired", [True, False])
def test_property_comparison_needs_the_property(gripper, fake_wmi, desired):
    c = cond.ConditionProperty("W", "skiros:Missing", "Gripper", ">", 0.0, desired)
    assert c.evaluate(gripper, fake_wmi()) is False


def test_property_incomparable_values_logged_false(gripper, fake_wmi, errors):
    c = cond.ConditionProperty("W", "skiros:StateProperty", "Gripper", ">", 3, True)
    assert c.evaluate(gripper, fake_wmi()) is False
    assert errors()


def test_property_unknown_operator_raises():
    with pytest.raises(ValueError, match="~"):
        cond.ConditionProperty("W", "skiros:Width", "Gripper", "~", 1, True)


def test_property_setDesiredState_on_abstract(gripper):
    cond.ConditionProperty("S", "skiros:StateProperty", "Template", "=", "Idle", True).setDesiredState(gripper)
    t = gripper["Template"].value
    assert t.getProperty("skiros:StateProperty").values == ["Idle"]
    cond.ConditionProperty("S", "skiros:StateProperty", "Template", "=", "Ready", True).setDesiredState(gripper)
    assert t.getProperty("skiros:StateProperty").values == ["Idle", "Ready"]
    cond.ConditionProperty("S", "skiros:StateProperty", "Template", "=", "Idle", False).setDesiredState(gripper)
    assert t.getProperty("skiros:StateProperty").values == ["Ready"]


def test_property_setDesiredState_leaves_concrete_elements(gripper):
    cond.ConditionProperty("S", "skiros:StateProperty", "Gripper", "=", "Busy", True).setDesiredState(gripper)
    assert gripper["Gripper"].value.getProperty("skiros:StateProperty").values == ["Idle", "Ready"]


def test_property_setDesiredState_only_for_equality(gripper):
    cond.ConditionProperty("W", "skiros:Width", "Template", ">", 0.02, True).setDesiredState(gripper)
    assert not gripper["Template"].value.hasProperty("skiros:Width")   # not an exact-value filter


def test_property_setTrue_writes_the_world_model(gripper, fake_wmi):
    wmi = fake_wmi()
    c = cond.ConditionProperty("S", "skiros:StateProperty", "Gripper", "=", "Busy", True)
    c.setTrue(gripper, wmi)
    g = gripper["Gripper"].value
    assert g.getProperty("skiros:StateProperty").values == ["Busy"]
    assert wmi.calls_of("update_element_properties") == [(g,)]
    assert c.evaluate(gripper, wmi)
    cond.ConditionProperty("S", "skiros:StateProperty", "Gripper", "=", "Busy", False).setTrue(gripper, wmi)
    assert not g.hasProperty("skiros:StateProperty", "Busy")


def test_property_description_equality_export(gripper, fake_wmi):
    c = cond.ConditionProperty("Idle", "skiros:StateProperty", "Gripper", "=", "Idle", True)
    assert c.getDescription() == "[Idle] Gripper-skiros:StateProperty-=Idle (True)"
    c.evaluate(gripper, fake_wmi())
    assert "rparts:GripperEffector-3" in c.getDescription()
    assert c.getKeys() == ["Gripper"]
    assert c.isEqual(cond.ConditionProperty("X", "skiros:StateProperty", "Gripper", "=", "Idle", True))
    assert c.hasConflict(cond.ConditionProperty("X", "skiros:StateProperty", "Gripper", "=", "Idle", False))
    assert not c.isEqual(cond.ConditionProperty("X", "skiros:StateProperty", "Gripper", "=", "Busy", True))
    assert not c.isEqual(cond.ConditionProperty("X", "skiros:StateProperty", "Gripper", ">", "Idle", True))
    c.remap("Gripper", "Tool")
    assert c.getKeys() == ["Tool"]
    e = c.toElement()
    assert e.type == "skiros:ConditionProperty"
    assert {p.key: p.value for p in e.properties} == {
        "skiros:hasSubject": "Tool", "skiros:appliedOnType": "skiros:StateProperty", "skiros:operator": "=",
        "skiros:desiredValue": "Idle", "skiros:desiredState": True}


# --- ConditionHasProperty -------------------------------------------------------------------------
@pytest.mark.parametrize("desired", [True, False])
def test_has_property_abstract_subject_depends_on_param_type(ph, fake_wmi, desired):
    assert cond.ConditionHasProperty("H", "skiros:Size", "Opt", desired).evaluate(ph, fake_wmi()) is True
    assert cond.ConditionHasProperty("H", "skiros:Size", "Thing", desired).evaluate(ph, fake_wmi()) is False


def test_has_property_concrete(ph, fake_wmi):
    o = ph["Object"].value
    has = cond.ConditionHasProperty("H", "skiros:Size", "Object", True)
    hasnt = cond.ConditionHasProperty("H", "skiros:Size", "Object", False)
    assert not has.evaluate(ph, fake_wmi()) and hasnt.evaluate(ph, fake_wmi())
    o.setProperty("skiros:Size", 2.0)
    o.getProperty("skiros:Size").unset()    # present but empty: not "has"
    assert not has.evaluate(ph, fake_wmi()) and hasnt.evaluate(ph, fake_wmi())
    o.setProperty("skiros:Size", 2.0)
    assert has.evaluate(ph, fake_wmi()) and not hasnt.evaluate(ph, fake_wmi())


def test_has_property_setDesiredState(ph):
    cond.ConditionHasProperty("H", "skiros:Size", "Thing", True).setDesiredState(ph)
    t = ph["Thing"].value
    assert t.getProperty("skiros:Size").values == [""]
    t.setProperty("skiros:Color", "red")
    cond.ConditionHasProperty("H", "skiros:Color", "Thing", True).setDesiredState(ph)
    assert t.getProperty("skiros:Color").values == ["red"]
    cond.ConditionHasProperty("H", "skiros:Size", "Thing", False).setDesiredState(ph)
    assert not t.hasProperty("skiros:Size")
    cond.ConditionHasProperty("H", "skiros:Size", "Object", True).setDesiredState(ph)
    assert not ph["Object"].value.hasProperty("skiros:Size")


def test_has_property_export():
    e = cond.ConditionHasProperty("H", "skiros:Size", "Thing", False).toElement()
    assert e.type == "skiros:ConditionHasProperty" and e.label == "H"
    assert {p.key: p.value for p in e.properties} == {
        "skiros:hasSubject": "Thing", "skiros:appliedOnType": "skiros:Size", "skiros:desiredState": False}


# --- ConditionIsSpecified / ConditionGenerate -----------------------------------------------------
@pytest.mark.parametrize("cls", [cond.ConditionIsSpecified, cond.ConditionGenerate])
@pytest.mark.parametrize("key,desired,expected", [("Object", True, True), ("Object", False, False),
                                                  ("Thing", True, False), ("Thing", False, True)])
def test_is_specified_and_generate_evaluate(ph, fake_wmi, cls, key, desired, expected):
    assert cls("S", key, desired).evaluate(ph, fake_wmi()) is expected


def test_is_specified_unset_param_is_not_specified(ph, fake_wmi):
    ph["Object"].unset()
    assert cond.ConditionIsSpecified("S", "Object", False).evaluate(ph, fake_wmi())


@pytest.mark.parametrize("cls", [cond.ConditionIsSpecified, cond.ConditionGenerate])
def test_is_specified_setDesiredState_changes_nothing(ph, cls):
    before = ph["Thing"].value.printState(verbose=True)
    cls("S", "Thing", True).setDesiredState(ph)
    assert ph["Thing"].value.printState(verbose=True) == before and ph["Thing"].value.type == "skiros:Product"


@pytest.mark.parametrize("cls", [cond.ConditionIsSpecified, cond.ConditionGenerate])
def test_is_specified_export(cls):
    e = cls("HasThing", "Thing", True).toElement()
    assert e.type == "skiros:" + cls.__name__ and e.label == "HasThing"
    assert {p.key: p.value for p in e.properties} == {"skiros:hasSubject": "Thing", "skiros:desiredState": True}


def test_generate_setTrue_adds_and_removes(ph, fake_wmi):
    wmi = fake_wmi()
    cond.ConditionGenerate("G", "Thing", True).setTrue(ph, wmi)
    assert len(wmi.calls_of("add_element")) == 1
    assert ph["Thing"].value.id == "skiros:Product-100"
    assert cond.ConditionGenerate("G", "Thing", True).evaluate(ph, wmi)
    cond.ConditionGenerate("C", "Object", False).setTrue(ph, wmi)
    assert [e.id for (e,) in wmi.calls_of("remove_element")] == [OBJ]


def test_is_specified_and_generate_compare_as_one_kind():
    has = cond.ConditionGenerate("HasX", "X", True)
    assert has.hasConflict(cond.ConditionIsSpecified("UnsetX", "X", False))
    assert has.isEqual(cond.ConditionIsSpecified("SetX", "X", True))
    assert cond.ConditionIsSpecified("UnsetX", "X", False).hasConflict(has)
    assert not has.isEqual(cond.ConditionGenerate("HasY", "Y", True))


def test_is_specified_keys_and_remap():
    c = cond.ConditionIsSpecified("S", "X", True)
    c.remap("X", "Y")
    assert c.getKeys() == ["Y"]
    assert c.getDescription().startswith("[S] Y")


# --- ConditionOnType ------------------------------------------------------------------------------


def test_on_type_setDesiredState_on_abstract_only(ph):
    cond.ConditionOnType("T", "Thing", "skiros:Starter").setDesiredState(ph)
    assert ph["Thing"].value.type == "skiros:Starter"
    cond.ConditionOnType("T", "Object", "skiros:Starter").setDesiredState(ph)
    assert ph["Object"].value.type == "skiros:Product"


def test_on_type_equality_and_export():
    c = cond.ConditionOnType("ObjOfType", "Obj", "skiros:Product")
    assert c.isEqual(cond.ConditionOnType("X", "Obj", "skiros:Product"))
    assert not c.isEqual(cond.ConditionOnType("X", "Obj", "skiros:Starter"))
    assert c.getKeys() == ["Obj"]
    assert c.getDescription() == "[ObjOfType] Obj-type-skiros:Product (True)"
    e = c.toElement()
    assert e.type == "skiros:ConditionOnType"
    assert {p.key: p.value for p in e.properties} == {"skiros:hasSubject": "Obj", "skiros:desiredValue": "skiros:Product"}


# --- ConditionOr ----------------------------------------------------------------------------------
def test_or_evaluate(ph, fake_wmi):
    wmi = fake_wmi()
    yes = cond.ConditionIsSpecified("Y", "Object", True)
    no = cond.ConditionIsSpecified("N", "Thing", True)
    assert cond.ConditionOr(True).addCondition(no).addCondition(yes).evaluate(ph, wmi) is True
    assert cond.ConditionOr(False).addCondition(no).addCondition(yes).evaluate(ph, wmi) is False
    assert cond.ConditionOr(True).addCondition(no).evaluate(ph, wmi) is False
    assert cond.ConditionOr(False).addCondition(no).evaluate(ph, wmi) is True


def test_or_forwards_setDesiredState_remap_and_keys(ph):
    c = cond.ConditionOr(True)
    c.addCondition(cond.ConditionOnType("T", "Thing", "skiros:Starter"))
    c.addCondition(cond.ConditionHasProperty("H", "skiros:Size", "Target", True))
    c.addCondition(cond.ConditionIsSpecified("S", "Thing", True))
    assert c.getKeys() == ["Thing", "Target"]
    c.setDesiredState(ph)
    assert ph["Thing"].value.type == "skiros:Starter"
    assert ph["Target"].value.hasProperty("skiros:Size")
    c.remap("Thing", "Item")
    assert c.getKeys() == ["Item", "Target"]


def test_or_equality_description_and_export():
    def make(state, value="skiros:A"):
        return cond.ConditionOr(state).addCondition(cond.ConditionOnType("T", "X", value))
    assert make(True).isEqual(make(True))
    assert make(True).hasConflict(make(False))
    assert not make(True).isEqual(make(True, "skiros:B"))
    text = make(True).getDescription()
    assert "[T] X-type-skiros:A (True)" in text and "Or" in text
    e = make(False).toElement()
    assert e.type == "skiros:ConditionOr"
    assert e.getProperty("skiros:desiredState").value is False
    assert [r["type"] for r in e._local_relations] == ["skiros:hasCondition"]
    assert e._local_relations[0]["dst"].type == "skiros:ConditionOnType"
