"""Param, ParamTypes and ParamHandler (reference §3.2, §3.3 and the blackboard rules of §3.8)."""

import copy
import time
from datetime import datetime, timedelta

import pytest

from skiros2_common.core.params import Param, ParamHandler, ParamTypes
from skiros2_common.core.world_element import Element


def obj(n=-1, etype="skiros:Product", label=""):
    """An element: abstract (n < 0) or with id ``etype-n``."""
    return Element(etype, label, f"{etype}-{n}" if n >= 0 else "")


# --- ParamTypes -----------------------------------------------------------------------------------
def test_param_types_values():
    assert [t.value for t in ParamTypes] == [1, 2, 3]
    assert [t.name for t in ParamTypes] == ["Required", "Optional", "Inferred"]


@pytest.mark.parametrize("given,expected", [(0, ParamTypes.Required), (1, ParamTypes.Optional),
                                            (2, ParamTypes.Inferred), (ParamTypes.Optional, ParamTypes.Optional)])
def test_param_accepts_enum_or_serialized_int(given, expected):
    p = Param("k", "d", 1, given)
    assert p.paramType is expected
    assert p.paramTypeIs(expected)
    assert not p.paramTypeIs([t for t in ParamTypes if t is not expected][0])


def test_param_rejects_unknown_type_int():
    with pytest.raises(ValueError):
        Param("k", "d", 1, 3)


# --- Param ----------------------------------------------------------------------------------------
def test_param_basic_fields():
    p = Param("Duration", "How long", 2.0, ParamTypes.Required)
    assert p.key == "Duration" and p.description == "How long"
    assert p.values == [2.0] and p.default == 2.0 and p.defaults == [2.0]
    assert p.getDefaultValue() == 2.0
    with pytest.raises(IndexError):
        p.getDefaultValue(3)          # as the original: None only when there is no default
    assert p.getDefaultValues() == [2.0]
    assert p.hasSpecifiedDefault() and p.hasDefaultValues()
    p.description = "new"
    p.paramType = 1
    assert p.description == "new" and p.paramType is ParamTypes.Optional


def test_param_of_type_has_no_default():
    p = Param("Out", "", int, ParamTypes.Optional)
    assert p.values == [] and p.defaults == [] and p.default is None and p.getDefaultValue(3) is None
    assert not p.hasSpecifiedDefault()
    assert p.hasDefaultValues()
    p.setValue(3)
    assert not p.hasDefaultValues()


def test_param_int_for_float_and_wrong_type_logged(errors):
    p = Param("Duration", "", 1.0, ParamTypes.Required)
    p.setValue(5)
    assert p.values == [5.0] and isinstance(p.value, float)
    p.setValue("five")
    p.setValues(["five"])
    p.addValue(None)
    assert p.values == [5.0]
    assert len(errors()) == 3


def test_default_is_a_deep_copy_of_the_initial_values():
    template = obj()
    p = Param("Obj", "", template, ParamTypes.Required)
    assert p.value is template
    assert p.default is not template and p.default.type == "skiros:Product"
    template.setProperty("skiros:Color", "red")
    assert not p.default.hasProperty("skiros:Color")


def test_setDefault_restores_a_copy_of_the_default():
    p = Param("N", "", [1, 2], ParamTypes.Required)
    p.setValues([9])
    p.setDefault()
    assert p.values == [1, 2]
    assert p.values is not p.defaults
    p.values.append(3)
    assert p.defaults == [1, 2]


def test_makeDefault_sets_values_and_default():
    p = Param("N", "", int, ParamTypes.Required)
    p.makeDefault([4, 5])
    assert p.values == [4, 5] and p.defaults == [4, 5]
    assert p.hasSpecifiedDefault()
    p.setValues([1])
    p.setDefault()
    assert p.values == [4, 5]


def test_makeDefault_wrong_type_changes_nothing(errors):
    p = Param("N", "", 2, ParamTypes.Required)
    p.setValues([5])
    p.makeDefault(["x"])
    assert errors()
    assert p.values == [5]
    assert p.defaults == [2]


def test_hasDefaultValues_for_element_params_after_reset():
    p = Param("Obj", "", obj(label="cup"), ParamTypes.Required)
    p.setDefault()
    assert p.hasDefaultValues()
    p.setValues([obj(3)])
    assert not p.hasDefaultValues()
    p.setDefault()
    assert p.hasDefaultValues()
    p.value.setProperty("skiros:Color", "red")
    assert not p.hasDefaultValues()


def test_hasChanges_with_datetime_and_float():
    p = Param("N", "", 1, ParamTypes.Required)
    before_dt = datetime.now()
    before = time.time()
    time.sleep(0.002)
    assert not p.hasChanges(datetime.now())
    p.setValue(2)
    assert p.hasChanges(before)
    assert p.hasChanges(before_dt)
    assert not p.hasChanges(time.time() + 1)
    assert not p.hasChanges(datetime.now() + timedelta(seconds=1))


def test_every_setter_stamps_last_update():
    p = Param("N", "", [1], ParamTypes.Required)
    for change in (lambda: p.setValue(2), lambda: p.setValues([3]), lambda: p.addValue(4), lambda: p.removeValue(4),
                   lambda: p.unset(), lambda: p.makeDefault([5]), lambda: p.setDefault()):
        t = time.time()
        time.sleep(0.001)
        change()
        assert p.hasChanges(t)


# --- Param.toElement ------------------------------------------------------------------------------
def test_toElement_plain_param():
    p = Param("Duration", "Wait time", 1.5, ParamTypes.Optional)
    p.setValue(3.0)
    e = p.toElement()
    assert e.type == "skiros:Parameter" and e.label == "Duration"
    assert e.getProperty("rdfs:comment").value == "Wait time"
    assert e.getProperty("skiros:ParameterType").value == 1
    assert e.getProperty("skiros:DataType").dataType() is float    # the type itself, as the original
    assert e.getProperty("skiros:DataType").values == []
    assert e.getProperty("skiros:Default").values == [1.5]
    assert e.getProperty("skiros:Value").values == [3.0]
    assert e.getRelations() == []


def test_toElement_type_only_param_has_no_default_nor_value():
    e = Param("Out", "", str, ParamTypes.Inferred).toElement()
    assert e.getProperty("skiros:DataType").dataType() is str and not e.getProperty("skiros:DataType").isSpecified()
    assert e.getProperty("skiros:ParameterType").value == 2
    assert not e.hasProperty("skiros:Default") and not e.hasProperty("skiros:Value")


def test_toElement_element_param():
    p = Param("Container", "where", obj(etype="skiros:Location"), ParamTypes.Required)
    p.setValues([obj(4, "skiros:Box"), obj(-1, "skiros:Box"), obj(7, "skiros:Box")])
    e = p.toElement()
    assert e.getProperty("skiros:DataType").value == "skiros:Location"   # the default element's type
    assert e.getProperty("skiros:ParameterType").value == 0
    assert e.getProperty("rdfs:comment").value == "where"
    assert not e.hasProperty("skiros:Default") and not e.hasProperty("skiros:Value")
    assert [(r["src"], r["type"], r["dst"]) for r in e.getRelations()] == [
        ("-1", "skiros:hasValue", "skiros:Box-4"), ("-1", "skiros:hasValue", "skiros:Box-7")]


# --- deepcopy semantics (§3.3) --------------------------------------------------------------------
def test_deepcopy_shares_the_value_list_in_place():
    p = Param("Objs", "", [obj(1), obj(2)], ParamTypes.Required)
    c = copy.deepcopy(p)
    assert c is not p and c.values is p.values
    c.addValue(obj(3))
    assert [e.id for e in p.values] == ["skiros:Product-1", "skiros:Product-2", "skiros:Product-3"]
    c.values.pop(0)
    assert len(p.values) == 2
    c.setValue(obj(9), 0)
    assert p.value.id == "skiros:Product-9"
    c.value.setProperty("skiros:Color", "red")
    assert p.value.getProperty("skiros:Color").value == "red"


def test_deepcopy_setValues_and_setDefault_rebind():
    p = Param("N", "", [1], ParamTypes.Required)
    c = copy.deepcopy(p)
    c.setValues([2, 3])
    assert p.values == [1] and c.values == [2, 3]
    c2 = copy.deepcopy(p)
    p.setValue(7)
    assert c2.values == [7]
    c2.setDefault()
    assert c2.values == [1] and p.values == [7]


def test_deepcopy_of_containers_holds_copies_not_the_same_params():
    p = Param("N", "", 1, ParamTypes.Required)
    d = copy.deepcopy({"N": p})
    assert d["N"] is not p and d["N"].values is p.values


# --- ParamHandler: map access ---------------------------------------------------------------------
@pytest.fixture
def ph():
    h = ParamHandler()
    h.addParam("Duration", 1.0, ParamTypes.Required, "seconds")
    h.addParam("Obj", obj(), ParamTypes.Inferred)
    h.addParam("Out", str, ParamTypes.Optional)
    return h


def test_addParam_and_access(ph):
    assert list(ph.keys()) == ["Duration", "Obj", "Out"]
    assert ph["Duration"].description == "seconds"
    assert ph.getParam("Duration") is ph["Duration"]
    assert ph.hasParam("Obj") and not ph.hasParam("Nope")
    assert "Obj" in ph and len(ph) == 3
    assert [p.key for p in ph.values()] == ["Duration", "Obj", "Out"]
    assert [k for k, _ in ph.items()] == ["Duration", "Obj", "Out"]
    assert ph.getParamMap()["Out"] is ph["Out"]
    assert ph.getParamValue("Duration") == 1.0
    assert ph.getParamValues("Duration") == [1.0]


def test_missing_key_logs_and_returns_none(ph, errors):
    assert ph["Nope"] is None
    assert ph.getParam("Nope") is None
    assert ph.getParamValue("Nope") is None
    assert ph.getParamValues("Nope") is None
    ph.specify("Nope", 3)
    ph.specifyDefault("Nope", 3)
    assert len(errors()) == 6
    assert all("Nope" in m for m in errors())
    assert not ph.isSpecified("Nope")


def test_constructor_from_dict_and_handler(ph):
    assert list(ParamHandler(ph.getParamMap()).keys()) == list(ph.keys())
    assert ParamHandler(ph)["Obj"] is ph["Obj"]
    assert len(ParamHandler()) == 0


def test_specify_and_specifyDefault(ph):
    ph.specify("Duration", 3)
    assert ph.getParamValues("Duration") == [3.0]
    assert ph["Duration"].defaults == [1.0]
    ph.specifyDefault("Out", ["a", "b"])
    assert ph["Out"].defaults == ["a", "b"] and ph.isSpecified("Out")


def test_specify_wrong_type_logged_and_ignored(ph, errors):
    ph.specify("Duration", "long")
    assert ph.getParamValue("Duration") == 1.0
    assert len(errors()) == 1


def test_isSpecified(ph):
    assert ph.isSpecified("Duration") and ph.isSpecified("Obj") and not ph.isSpecified("Out")


def test_setDefault_all_one_and_list(ph):
    for k, v in (("Duration", 9.0), ("Out", "x")):
        ph.specify(k, v)
    ph.setDefault("Duration")
    assert ph.getParamValue("Duration") == 1.0 and ph.getParamValue("Out") == "x"
    ph.specify("Duration", 9.0)
    ph.setDefault(["Duration", "Out"])
    assert ph.getParamValue("Duration") == 1.0 and not ph.isSpecified("Out")
    ph.specify("Duration", 9.0)
    ph.specify("Obj", obj(3))
    ph.setDefault()
    assert ph.getParamValue("Duration") == 1.0
    assert ph.getParamValue("Obj").id == ""


def test_getCopy_and_reset_copy_params_shallowly(ph):
    c = ph.getCopy()
    assert isinstance(c, dict) and list(c) == list(ph.keys())
    assert c["Obj"] is not ph["Obj"] and c["Obj"].values is ph["Obj"].values
    c["Duration"].setValues([5.0])
    assert ph.getParamValue("Duration") == 1.0
    other = ParamHandler()
    other.reset(ph)
    assert list(other.keys()) == list(ph.keys()) and other["Duration"] is not ph["Duration"]
    other.reset({"A": Param("A", "", 1, ParamTypes.Required)})
    assert list(other.keys()) == ["A"]


def test_getElementParams_and_filtered(ph):
    assert list(ph.getElementParams()) == ["Obj"]
    assert list(ph.getParamMapFiltered(ParamTypes.Optional)) == ["Out"]
    assert list(ph.getParamMapFiltered([ParamTypes.Required, ParamTypes.Inferred])) == ["Duration", "Obj"]


def test_remap_renames_and_keeps_order(ph):
    ph.remap("Obj", "Target")
    assert list(ph.keys()) == ["Duration", "Target", "Out"]
    assert ph["Target"].key == "Target"
    assert not ph.hasParam("Obj")
    ph.remap("Missing", "X")
    assert list(ph.keys()) == ["Duration", "Target", "Out"]


def test_remap_onto_existing_key_is_refused(ph, errors):
    ph.remap("Duration", "Out")
    assert errors()
    assert list(ph.keys()) == ["Duration", "Obj", "Out"]
    assert ph["Duration"].key == "Duration" and ph["Out"].dataType() is str


def test_printState(ph):
    text = ph.printState()
    assert "Duration:[1.0]" in text and "Out:[]" in text


# --- merge: the blackboard update rule ------------------------------------------------------------
def test_merge_returns_new_map_and_leaves_self_unchanged():
    bb = ParamHandler()
    bb.addParam("A", 1, ParamTypes.Required)
    bb.addParam("B", 2, ParamTypes.Required)
    node = ParamHandler()
    node.addParam("A", 10, ParamTypes.Required)     # specified: copied
    node.addParam("B", int, ParamTypes.Optional)    # unspecified: key deleted
    node.addParam("C", 3, ParamTypes.Required)      # new and specified: added
    node.addParam("D", str, ParamTypes.Optional)    # new and unspecified: not added
    merged = bb.merge(node)
    assert isinstance(merged, dict)
    assert list(merged) == ["A", "C"]
    assert merged["A"].values == [10] and merged["C"].values == [3]
    assert merged["C"] is not node["C"]
    assert list(bb.keys()) == ["A", "B"] and bb.getParamValue("A") == 1
    bb.reset(merged)
    assert list(bb.keys()) == ["A", "C"] and bb.getParamValue("A") == 10


def test_merge_copies_values_not_the_list():
    bb = ParamHandler()
    bb.addParam("A", 1, ParamTypes.Required)
    node = ParamHandler()
    node.addParam("A", [5, 6], ParamTypes.Required)
    merged = bb.merge(node)
    assert merged["A"].values == [5, 6]
    node["A"].setValue(9)
    assert merged["A"].values == [5, 6]


def test_merge_unset_trick_removes_bb_key():
    bb = ParamHandler()
    bb.addParam("Obj", obj(3), ParamTypes.Inferred)
    node = ParamHandler()
    node.addParam("Obj", obj(3), ParamTypes.Inferred)
    node["Obj"].unset()
    assert "Obj" not in bb.merge(node)


def test_merge_accepts_a_dict_and_a_type_change():
    bb = ParamHandler()
    bb.addParam("A", 1, ParamTypes.Required)
    merged = bb.merge({"A": Param("A", "", "text", ParamTypes.Required)})
    assert merged["A"].values == ["text"] and merged["A"].dataType() is str


# --- specifyParams / specifyParamsDefault --------------------------------------------------------
def _bb(**values):
    h = ParamHandler()
    for k, v in values.items():
        h.addParam(k, v, ParamTypes.Required)
    return h


def test_specifyParams_copies_shared_keys_only():
    target = ParamHandler()
    target.addParam("N", 2, ParamTypes.Required)
    target.addParam("Out", int, ParamTypes.Optional)
    target.specifyParams(_bb(N=5, Out=7, Other="x"))
    assert target.getParamValue("N") == 5 and target.getParamValue("Out") == 7
    assert not target.hasParam("Other")


def test_specifyParams_keep_default_keeps_plain_value_defaults():
    target = ParamHandler()
    target.addParam("N", 2, ParamTypes.Required)      # value default: kept
    target.addParam("Out", int, ParamTypes.Optional)  # type only: overwritten
    target.specifyParams(_bb(N=5, Out=7), keep_default=True)
    assert target.getParamValue("N") == 2
    assert target.getParamValue("Out") == 7


def test_specifyParams_keep_default_element_params():
    target = ParamHandler()
    target.addParam("Abstract", obj(), ParamTypes.Inferred)       # abstract default: overwritten
    target.addParam("Concrete", obj(1), ParamTypes.Required)      # concrete default: kept ...
    target.addParam("Same", obj(2), ParamTypes.Required)          # ... unless the ids are the same
    target.addParam("Type", Element, ParamTypes.Required)         # no default: overwritten
    bb = ParamHandler()
    bb.addParam("Abstract", obj(5), ParamTypes.Inferred)
    bb.addParam("Concrete", obj(6), ParamTypes.Required)
    same = obj(2, label="updated")
    bb.addParam("Same", same, ParamTypes.Required)
    bb.addParam("Type", obj(8), ParamTypes.Required)
    target.specifyParams(bb, keep_default=True)
    assert target.getParamValue("Abstract").id == "skiros:Product-5"
    assert target.getParamValue("Concrete").id == "skiros:Product-1"
    assert target.getParamValue("Same") is same
    assert target.getParamValue("Type").id == "skiros:Product-8"


def test_specifyParams_without_keep_default_overwrites_everything():
    target = ParamHandler()
    target.addParam("N", 2, ParamTypes.Required)
    target.addParam("Concrete", obj(1), ParamTypes.Required)
    bb = _bb(N=5)
    bb.addParam("Concrete", obj(6), ParamTypes.Required)
    target.specifyParams(bb, keep_default=False)
    assert target.getParamValue("N") == 5
    assert target.getParamValue("Concrete").id == "skiros:Product-6"
    assert target["N"].defaults == [2]


def test_specifyParams_copies_an_unset_value():
    target = ParamHandler()
    target.addParam("Out", int, ParamTypes.Optional)
    target.specify("Out", 3)
    source = ParamHandler()
    source.addParam("Out", int, ParamTypes.Optional)
    target.specifyParams(source)
    assert not target.isSpecified("Out")


def test_specifyParams_rebinds_the_target_list():
    target = _bb(N=2)
    held = target["N"].values
    source = _bb(N=5)
    target.specifyParams(source)
    source["N"].setValue(6)
    assert target.getParamValue("N") == 5 and held == [2]


def test_specifyParamsDefault():
    target = ParamHandler()
    target.addParam("N", 2, ParamTypes.Required)
    target.addParam("Out", int, ParamTypes.Optional)
    target.specifyParamsDefault(_bb(N=5, Out=7, Other=1))
    assert target["N"].defaults == [5] and target["N"].values == [5]
    assert target["Out"].defaults == [7]
    assert not target.hasParam("Other")
    target.specify("N", 1)
    target.setDefault()
    assert target.getParamValue("N") == 5


def test_get_is_a_lookup_without_the_error_log(ph, errors):
    assert ph.get("missing") is None and ph.get("missing", "fallback") == "fallback"
    assert ph.get(next(iter(ph))) is ph[next(iter(ph))]
    assert errors() == []
