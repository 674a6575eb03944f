"""Property: a key with a typed list of values (reference §3.3)."""

import pytest

from skiros2_common.core.property import Property, parse_bool
from skiros2_common.core.world_element import Element


# --- construction ---------------------------------------------------------------------------------
def test_single_value_infers_type():
    p = Property("skiros:Size", 3)
    assert p.key == "skiros:Size"
    assert p.dataType() is int
    assert p.values == [3]
    assert p.value == 3
    assert p.isSpecified() and not p.isList()


def test_list_takes_type_of_first_and_keeps_order():
    p = Property("k", ["a", "b", "c"])
    assert p.dataType() is str
    assert p.values == ["a", "b", "c"]
    assert p.isList()


def test_type_gives_empty_property():
    p = Property("k", float)
    assert p.dataType() is float
    assert p.values == []
    assert p.value is None
    assert not p.isSpecified()


def test_element_type_and_element_value():
    assert Property("k", Element).dataType() is Element
    e = Element("skiros:Product")
    p = Property("k", e)
    assert p.dataType() is Element and p.value is e


def test_mixed_list_raises():
    with pytest.raises(ValueError, match="mixed"):
        Property("k", [1, "a"])


def test_empty_list_raises():
    with pytest.raises(ValueError):
        Property("k", [])


def test_float_list_accepts_ints_and_converts():
    p = Property("k", [1.5, 2])
    assert p.values == [1.5, 2.0]
    assert all(isinstance(v, float) for v in p.values)


def test_dict_and_list_values():
    d = Property("k", {"a": 1})
    assert d.dataType() is dict and d.value == {"a": 1}
    lst = Property("k", [[1, 2], [3]])
    assert lst.dataType() is list and lst.values == [[1, 2], [3]]


# --- type checks ----------------------------------------------------------------------------------
def test_dataTypeIs_type_and_instance():
    p = Property("k", 1.0)
    assert p.dataTypeIs(float)
    assert p.dataTypeIs(2.0)
    assert p.dataTypeIs(2)          # ints are accepted where floats are expected
    assert not p.dataTypeIs(str)
    assert not p.dataTypeIs("2.0")
    assert not p.dataTypeIs(True)   # a bool is not a number here
    assert Property("k", Element).dataTypeIs(Element("x"))
    assert not Property("k", Element).dataTypeIs("skiros:Product-1")


def test_makeInstance():
    assert Property("k", float).makeInstance() == 0.0
    assert Property("k", str).makeInstance() == ""
    assert isinstance(Property("k", Element).makeInstance(), Element)


# --- setters --------------------------------------------------------------------------------------
def test_setValue_index_and_append():
    p = Property("k", ["a", "b"])
    p.setValue("z")
    assert p.values == ["z", "b"]
    p.setValue("y", 1)
    assert p.values == ["z", "y"]
    p.setValue("w", 7)  # past the end appends
    assert p.values == ["z", "y", "w"]


def test_value_property_sets_first():
    p = Property("k", [1, 2])
    p.value = 5
    assert p.values == [5, 2]


def test_setValue_int_for_float_converts():
    p = Property("k", 1.0)
    p.setValue(3)
    assert p.value == 3.0 and isinstance(p.value, float)


def test_setValues_list_single_and_none():
    p = Property("k", 1)
    p.setValues([4, 5])
    assert p.values == [4, 5]
    p.setValues(6)
    assert p.values == [6]
    p.values = [7, 8]
    assert p.values == [7, 8]
    p.setValues(None)
    assert p.values == [] and p.dataType() is int


def test_setValues_rebinds_a_fresh_list():
    p = Property("k", 1)
    held = p.values
    src = [2, 3]
    p.setValues(src)
    assert p.values is not held and p.values is not src
    src.append(4)
    assert p.values == [2, 3]


@pytest.mark.parametrize("call", [
    lambda p: p.setValue("x"),
    lambda p: p.setValue("x", 5),
    lambda p: p.setValues(["x"]),
    lambda p: p.setValues([2.0, "x"]),
    lambda p: p.setValues("x"),
    lambda p: p.addValue("x"),
    lambda p: setattr(p, "value", "x"),
    lambda p: setattr(p, "values", ["x"]),
])
def test_wrong_type_logs_error_and_leaves_values(call, errors):
    p = Property("skiros:Width", [1.0, 2.0])
    call(p)
    assert p.values == [1.0, 2.0]
    assert p.dataType() is float
    assert len(errors()) == 1
    assert "skiros:Width" in errors()[0]


def test_addValue_removeValue_find():
    p = Property("k", "a")
    p.addValue("b")
    p.addValue("a")
    assert p.values == ["a", "b", "a"]
    assert p.find("b") == 1
    assert p.find("zz") == -1
    assert p.removeValue("a") is True
    assert p.values == ["b", "a"]      # first match only
    assert p.removeValue("zz") is False
    assert p.values == ["b", "a"]


def test_find_element_by_identity():
    a, b = Element("t"), Element("t")
    p = Property("k", [a, b])
    assert p.find(b) == 1
    assert p.removeValue(a)
    assert p.values == [b]


def test_getValue_and_getValues():
    p = Property("k", [1, 2])
    assert p.getValue() == 1
    assert p.getValue(1) == 2
    with pytest.raises(IndexError):
        p.getValue(5)           # None only when the property has no value (the original's behaviour)
    assert Property("k", int).getValue() is None
    assert p.getValues() is p.values


def test_unset_keeps_type():
    p = Property("k", [1, 2])
    p.unset()
    assert p.values == [] and not p.isSpecified()
    p.setValue(3)
    assert p.values == [3]
    p.setValue("x")
    assert p.values == [3]


def test_setters_stamp_last_update():
    p = Property("k", 1)
    for change in (lambda: p.setValue(2), lambda: p.setValues([3]), lambda: p.addValue(4),
                   lambda: p.removeValue(4), lambda: p.unset()):
        p.last_update = 0.0
        change()
        assert p.last_update > 0.0


# --- strings --------------------------------------------------------------------------------------
def test_setValueFromStr_uses_type():
    p = Property("k", int)
    p.setValueFromStr("42")
    assert p.values == [42]
    f = Property("k", float)
    f.setValueFromStr("2.5")
    assert f.values == [2.5]
    s = Property("k", ["a", "b"])
    s.setValueFromStr("c", 1)
    assert s.values == ["a", "c"]


def test_setValueFromStr_dict_and_list_literal():
    d = Property("k", dict)
    d.setValueFromStr("{'a': 1, 'b': [2, 3]}")
    assert d.values == [{"a": 1, "b": [2, 3]}]
    lst = Property("k", list)
    lst.setValueFromStr("[1, 'x']")
    assert lst.values == [[1, "x"]]


@pytest.mark.parametrize("text,expected", [("true", True), ("False", False), ("0", False), ("1", True)])
def test_setValueFromStr_bool(text, expected):
    p = Property("k", bool)
    p.setValueFromStr(text)
    assert p.values == [expected]


def test_setValueFromStr_bad_text_raises():
    with pytest.raises(ValueError, match="k"):
        Property("k", int).setValueFromStr("abc")
    with pytest.raises(ValueError):
        Property("k", dict).setValueFromStr("{not python")
    with pytest.raises(ValueError):
        parse_bool("maybe")


def test_setValuesFromStr_and_getValuesStr():
    p = Property("k", float)
    p.setValuesFromStr("1;2.5;3")
    assert p.values == [1.0, 2.5, 3.0]
    assert p.getValuesStr() == "1.0;2.5;3.0"
    with pytest.raises(ValueError):
        p.setValuesFromStr("")  # one empty item, which is no float (the original's behaviour)
    assert p.values == [1.0, 2.5, 3.0]
    s = Property("k", str)
    s.setValuesFromStr("a;b")
    assert s.getValuesStr() == "a;b"
    s.setValuesFromStr("")
    assert s.values == [""]
    with pytest.raises(ValueError):
        Property("k", int).setValuesFromStr("1;x")


def test_printState_and_truncation():
    assert Property("skiros:Size", [1, 2]).printState() == "skiros:Size:[1, 2]"
    assert repr(Property("k", "a")) == "k:['a']"
    long = Property("k", "x" * 2000).printState()
    assert len(long) < 520
    assert long.startswith("k:['xxx")
