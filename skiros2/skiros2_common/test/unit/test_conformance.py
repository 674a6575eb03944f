"""The original's exact semantics that skill libraries rely on (reference §3.3, §4.1, §4.1a, §4.2), method by method.

Each test is one documented behaviour; a table holds its cases. Where this project deviates on purpose (package
README, "Deviations from the original"), the case says so in a comment.
"""

import copy
import json
from datetime import datetime

import pytest

import skiros2_common.ros.utils as utils
import skiros2_msgs.msg as msgs
from skiros2_common.core.params import Param, ParamHandler, ParamTypes
from skiros2_common.core.property import EmptyListError, Property
from skiros2_common.core.world_element import Element


def state(prop):
    return prop.dataType(), list(prop.values)


# --- §3.3 Property --------------------------------------------------------------------------------
@pytest.mark.parametrize("value,expected", [
    (3, (int, [3])),
    ("a", (str, ["a"])),
    ([1.0, 2.0], (float, [1.0, 2.0])),
    ([True, 1], (bool, None)),          # mixed: the type of the first value decides, 1 is no bool
    (float, (float, [])),
    (Element, (Element, [])),
    ({"a": 1}, (dict, [{"a": 1}])),
])
def test_property_constructor(value, expected):
    if expected[1] is None:
        with pytest.raises(ValueError):
            Property("k", value)
        return
    assert state(Property("k", value)) == expected


def test_property_from_empty_list_raises_value_and_index_error():
    for cls in (ValueError, IndexError):     # the original raised IndexError; both catch it
        with pytest.raises(cls):
            Property("k", [])
    assert issubclass(EmptyListError, ValueError) and issubclass(EmptyListError, IndexError)


@pytest.mark.parametrize("prop,probe,expected", [
    (Property("k", 1.0), float, True),
    (Property("k", 1.0), int, False),
    (Property("k", 1), bool, False),           # a type: exactly the property's type (not a subclass)
    (Property("k", 1), True, True),            # an instance: isinstance (a bool is an int)
    (Property("k", 1.0), 2, True),             # deviation: an int is accepted where floats are expected
    (Property("k", 1.0), True, False),         # ... but a bool is not a number here
    (Property("k", Element), Element, True),
    (Property("k", Element), Element("x"), True),
    (Property("k", "a"), "b", True),
    (Property("k", "a"), str, True),
    (Property("k", "a"), 3, False),
])
def test_property_dataTypeIs(prop, probe, expected):
    assert prop.dataTypeIs(probe) is expected


@pytest.mark.parametrize("values,index,expected", [
    ([], 0, None), ([], 5, None),              # None when the property has no value
    ([1, 2], 0, 1), ([1, 2], 1, 2), ([1, 2], -1, 2),
    ([1, 2], 2, IndexError),                   # a value list without that index: IndexError, as the original
])
def test_property_getValue(values, index, expected):
    p = Property("k", values or int)
    if expected is IndexError:
        with pytest.raises(IndexError):
            p.getValue(index)
    else:
        assert p.getValue(index) == expected


@pytest.mark.parametrize("start,call,expected", [
    ([1, 2], lambda p: p.setValue(9), [9, 2]),
    ([1, 2], lambda p: p.setValue(9, 1), [1, 9]),
    ([1, 2], lambda p: p.setValue(9, 5), [1, 2, 9]),            # an index past the end appends
    ([1, 2], lambda p: p.setValues(7), [7]),
    ([1, 2], lambda p: p.setValues([7, 8]), [7, 8]),
    ([1, 2], lambda p: p.setValues(None), []),                  # None clears
    ([1, 2], lambda p: p.setValues([]), []),
    ([1, 2], lambda p: p.addValue(3), [1, 2, 3]),
    ([1, 2, 1], lambda p: p.removeValue(1), [2, 1]),            # the first match only
    ([1, 2], lambda p: p.removeValue(5), [1, 2]),               # absent: nothing happens
    ([1, 2], lambda p: p.unset(), []),
    ([1, 2], lambda p: setattr(p, "value", 4), [4, 2]),
    ([1, 2], lambda p: setattr(p, "values", 4), [4]),
])
def test_property_setters(start, call, expected):
    p = Property("k", start)
    call(p)
    assert p.values == expected and p.dataType() is int


@pytest.mark.parametrize("call", [
    lambda p: p.setValue("x"), lambda p: p.setValues("x"), lambda p: p.setValues([3, "x"]), lambda p: p.addValue("x"),
    lambda p: p.setValues(float),
])
def test_property_type_mismatch_is_logged_and_ignored(call, errors):
    p = Property("k", [1, 2])
    call(p)
    assert p.values == [1, 2] and len(errors()) == 1


@pytest.mark.parametrize("ptype,text,expected", [
    (int, "7", [7]),
    (float, "2.5", [2.5]),
    (str, "a b", ["a b"]),
    (dict, "{'a': [1, 2]}", [{"a": [1, 2]}]),   # dict through ast.literal_eval, never eval
    (bool, "false", [False]),                  # deviation: the original's bool("false") was True
    (list, "[1, 'x']", [[1, "x"]]),            # deviation: a list literal (the original made list("...") of chars)
])
def test_property_setValueFromStr(ptype, text, expected):
    p = Property("k", ptype)
    p.setValueFromStr(text)
    assert p.values == expected


@pytest.mark.parametrize("ptype,text,expected", [
    (float, "1;2.5", [1.0, 2.5]),
    (str, "a;b;", ["a", "b", ""]),             # every item counts, an empty one too
    (str, "", [""]),
    (int, "", ValueError),                     # one empty item, which is no int
    (int, "1;x", ValueError),                  # nothing changes when one item does not parse
])
def test_property_setValuesFromStr(ptype, text, expected):
    p = Property("k", ptype)
    p.setValues([ptype()])
    if expected is ValueError:
        with pytest.raises(ValueError):
            p.setValuesFromStr(text)
        assert p.values == [ptype()]
    else:
        p.setValuesFromStr(text)
        assert p.values == expected
        assert p.getValuesStr() == ";".join(str(v) for v in expected)


def test_property_printState_exact_text():
    """Reference §4.1a: ``"{key}:{str(values)}"``; 500 characters of values or more: the first 500 and " ...]"."""
    cases = [
        (Property("k", int), "k:[]"),
        (Property("MyDict", dict), "MyDict:[]"),
        (Property("k", ["a", "b"]), "k:['a', 'b']"),
        (Property("k", [{"MyTraj": "Ue"}]), "k:[{'MyTraj': 'Ue'}]"),
    ]
    for prop, text in cases:
        assert prop.printState() == text and repr(prop) == text
    below = Property("k", "x" * 495)           # str(values) == "['xxx...']": 499 characters
    assert below.printState() == "k:" + str(below.values)
    at = Property("k", "x" * 496)              # 500 characters: cut
    assert at.printState() == "k:" + str(at.values)[:500] + " ...]"
    assert len(Property("k", "x" * 5000).printState()) == len("k:") + 500 + len(" ...]")


# --- §3.3 Param -----------------------------------------------------------------------------------
def test_param_defaults():
    cases = [  # (value given, defaults, default, getDefaultValue(0), hasSpecifiedDefault)
        (2.0, [2.0], 2.0, 2.0, True),
        ([1, 2], [1, 2], 1, 1, True),
        (int, [], None, None, False),
    ]
    for value, defaults, default, first, specified in cases:
        p = Param("P", "d", value, ParamTypes.Required)
        assert (p.defaults, p.default, p.getDefaultValue(), p.hasSpecifiedDefault()) == (defaults, default, first,
                                                                                         specified)
        assert p.getDefaultValues() is p.defaults
    with pytest.raises(IndexError):
        Param("P", "", [1, 2], ParamTypes.Required).getDefaultValue(2)


def test_param_hasChanges_takes_the_original_arguments():
    p = Param("P", "", 1, ParamTypes.Required)
    t = p.last_update
    assert not p.hasChanges(t)
    before = datetime.now()
    p.setValue(2)
    assert p.hasChanges(before) and p.hasChanges(t, tolerance=0)
    assert not p.hasChanges(p.last_update + 1.0, tolerance=1)


@pytest.mark.parametrize("param,expected", [
    (Param("Duration", "secs", 1.5, ParamTypes.Optional),
     {"rdfs:comment": (str, ["secs"]), "skiros:ParameterType": (int, [1]), "skiros:DataType": (float, []),
      "skiros:Default": (float, [1.5]), "skiros:Value": (float, [1.5])}),
    (Param("Out", "", int, ParamTypes.Inferred),     # the type itself: an empty property of that type
     {"rdfs:comment": (str, [""]), "skiros:ParameterType": (int, [2]), "skiros:DataType": (int, [])}),
    (Param("Traj", "", dict, ParamTypes.Required),
     {"rdfs:comment": (str, [""]), "skiros:ParameterType": (int, [0]), "skiros:DataType": (dict, [])}),
    (Param("Arm", "the arm", Element("rparts:ArmDevice"), ParamTypes.Inferred),
     {"rdfs:comment": (str, ["the arm"]), "skiros:ParameterType": (int, [2]),
      "skiros:DataType": (str, ["rparts:ArmDevice"])}),
])
def test_param_toElement(param, expected):
    e = param.toElement()
    assert (e.type, e.label) == ("skiros:Parameter", param.key)
    assert {p.key: state(p) for p in e.properties} == expected


def test_param_toElement_links_the_element_values_with_an_id():
    p = Param("Obj", "", Element("skiros:Product"), ParamTypes.Required)
    p.setValues([Element("skiros:Box", "", "skiros:Box-4"), Element("skiros:Box"), Element("skiros:Box", "", "b-7")])
    assert [(r["src"], r["type"], r["dst"]) for r in p.toElement().getRelations()] == [
        ("-1", "skiros:hasValue", "skiros:Box-4"), ("-1", "skiros:hasValue", "b-7")]


def test_param_deepcopy_shares_values():
    p = Param("P", "", [1], ParamTypes.Required)
    c = copy.deepcopy(p)
    c.addValue(2)
    assert p.values == [1, 2]      # in-place changes are seen by every holder (§3.3)
    c.setValues([5])
    assert p.values == [1, 2]      # setValues rebinds


# --- §3.3 ParamHandler ----------------------------------------------------------------------------
def test_paramhandler_printState_exact_text():
    """Reference §4.1a: every entry ends with a space; an Element param with a value prints ``key: <element>``."""
    cases = []
    ph = ParamHandler()
    cases.append((ph, ""))
    ph = ParamHandler()
    ph.addParam("MyDict", dict, ParamTypes.Required)
    cases.append((ph, "MyDict:[] "))
    ph = ParamHandler()
    ph.addParam("Trajectory", dict, ParamTypes.Required)
    ph.specify("Trajectory", {"MyTraj": "Ue"})
    cases.append((ph, "Trajectory:[{'MyTraj': 'Ue'}] "))
    ph = ParamHandler()
    ph.addParam("MyDict", dict, ParamTypes.Required)
    ph.addParam("MyList", list, ParamTypes.Required)
    cases.append((ph, "MyDict:[] MyList:[] "))
    ph = ParamHandler()
    ph.addParam("Obj", Element("skiros:Product", "cup", "skiros:Product-3"), ParamTypes.Required)
    ph.addParam("Empty", Element, ParamTypes.Optional)
    ph.addParam("N", 2, ParamTypes.Required)
    cases.append((ph, "Obj: skiros:Product-3-cup Empty:[] N:[2] "))
    for handler, text in cases:
        assert handler.printState() == text


def test_paramhandler_printState_after_setDefault():
    ph = ParamHandler()
    ph.addParam("Trajectory", dict, ParamTypes.Required)
    ph.specify("Trajectory", {"MyTraj": "Ue"})
    ph.setDefault("Trajectory")
    assert ph.printState() == "Trajectory:[] "


def test_paramhandler_getElementParams_are_the_params_holding_an_element():
    ph = ParamHandler()
    ph.addParam("Template", Element("skiros:Product"), ParamTypes.Inferred)
    ph.addParam("TypeOnly", Element, ParamTypes.Optional)        # no value: not one (as the original)
    ph.addParam("N", 1, ParamTypes.Required)
    assert list(ph.getElementParams()) == ["Template"]
    ph.specify("TypeOnly", Element("skiros:Box", "", "skiros:Box-1"))
    assert list(ph.getElementParams()) == ["Template", "TypeOnly"]


def test_paramhandler_missing_key():
    ph = ParamHandler()
    ph.addParam("A", 1, ParamTypes.Required)
    cases = [lambda: ph["B"], lambda: ph.getParam("B"), lambda: ph.getParamValue("B"), lambda: ph.getParamValues("B"),
             lambda: ph.specify("B", 1), lambda: ph.specifyDefault("B", 1)]
    for call in cases:
        assert call() is None          # logged, None: libraries rely on it (kept quirk)


def test_paramhandler_merge_rule():
    bb = ParamHandler()
    for key, value in (("Kept", 1), ("Copied", 2), ("Removed", 3)):
        bb.addParam(key, value, ParamTypes.Required)
    node = ParamHandler()
    node.addParam("Copied", 20, ParamTypes.Required)
    node.addParam("Removed", int, ParamTypes.Required)       # unspecified in other: the key is deleted
    node.addParam("Added", 4, ParamTypes.Required)           # new and specified: added
    node.addParam("NotAdded", int, ParamTypes.Required)      # new, unspecified: not added
    merged = bb.merge(node)
    assert {k: p.values for k, p in merged.items()} == {"Kept": [1], "Copied": [20], "Added": [4]}


# --- §4.1 / §4.1a Element -------------------------------------------------------------------------
@pytest.mark.parametrize("eid,number", [
    ("skiros:Scene-0", 0), ("cora:Robot-1", 1), ("skiros:Starter-145", 145),
    ("skiros:Thing-3-copy", 3),                                   # between the first and the second "-"
    ("http://rvmi.aau.dk/ontologies/skiros.owl#Product-7", 7),
    ("http://my-lab.org/onto.owl#Cup-2", 2),                      # after the "#"
    ("", -1), ("skiros:Scene", -1),
    ("skiros:Scene-x", -1), ("a-b-3", -1),                        # deviation: -1 where the original raised ValueError
])
def test_element_getIdNumber(eid, number):
    assert Element("t", "", eid).getIdNumber() == number


def test_element_setProperty_sequences():
    """Reference §4.1a, ``setProperty(key, value, datatype=None, force_convertion=False)``, call after call."""
    cases = [
        # (calls on one element, expected (type, values) of "k")
        ([("k", float), ("k", 0.0)], (float, [0.0])),                       # declared with a type, then valued
        ([("k", float)], (float, [])),
        ([("k", float), ("k", 2)], (float, [2.0])),                         # deviation: int accepted for float
        ([("k", float), ("k", "x")], (float, [])),                          # logged, ignored
        ([("k", 1.5), ("k", [1.0, 2.0])], (float, [1.0, 2.0])),
        ([("k", 1.5), ("k", None)], (float, [])),                           # None clears an existing property
        ([("k", None)], (str, [])),                                         # deviation: NoneType [None] before
        ([("k", [])], (str, [])),                                           # deviation: IndexError before
        ([("k", "a"), ("k", 3)], (str, ["a"])),                             # an existing property keeps its type
        ([("k", "a"), ("k", 3, None, True)], (str, ["3"])),                 # unless force_convertion
        ([("k", 1.0), ("k", ["2.5", 3], None, True)], (float, [2.5, 3.0])),
        ([("k", 1.0), ("k", "x", None, True)], (float, [1.0])),             # deviation: logged (the original raised)
        ([("k", "a"), ("k", "2", "xsd:int")], (int, [2])),                  # deviation: the original left it empty
        ([("k", "a"), ("k", "x", "xsd:int")], (int, [])),                   # replaced by an int property, empty
        ([("k", None, "xsd:double")], (float, [])),
        ([("k", 3, "xsd:string")], (str, ["3"])),
        ([("k", "true", "xsd:boolean")], (bool, [True])),
        ([("k", 1.0), ("k", "v", "xsd:nonsense")], (str, ["v"])),           # unknown datatype: typed from the value
        ([("k", 1.0), ("k", 2.0, "")], (float, [2.0])),                     # an empty datatype is no datatype
    ]
    for calls, expected in cases:
        e = Element("t")
        for args in calls:
            e.setProperty(*args)
        assert state(e.getProperty("k")) == expected, calls


def test_element_hasProperty():
    """Reference §4.1a: absent -> False; with a value: whether it is among the values; else isSpecified() or not
    not_none (a typed property without value is there, but not with not_none)."""
    e = Element("t")
    e.setProperty("Typed", float)
    e.setProperty("Tags", ["a", "b"])
    cases = [
        (("Missing",), False), (("Missing", "a"), False), (("Missing", None, True), False),
        (("Typed",), True), (("Typed", None, True), False), (("Typed", 0.0), False),
        (("Tags",), True), (("Tags", None, True), True), (("Tags", "b"), True), (("Tags", "z"), False),
        (("Tags", "a", True), True),
    ]
    for args, expected in cases:
        assert e.hasProperty(*args) is expected, args


def test_element_appendProperty_creates_as_setProperty():
    e = Element("t")
    e.appendProperty("k", float)            # absent: as setProperty -> a typed, empty property
    e.appendProperty("k", 1.0)
    e.appendProperty("k", 2.0)
    assert state(e.getProperty("k")) == (float, [1.0, 2.0])


def test_element_getRelations_filters():
    e = Element("t", "", "t-1")
    e.addRelation("-1", "skiros:contain", "a-1")
    e.addRelation("-1", "skiros:hasA", "b-1")
    e.addRelation("c-1", "skiros:contain", "-1")
    cases = [
        ({}, 3), ({"pred": ""}, 3), ({"pred": []}, 3), ({"pred": [""]}, 3), ({"pred": ["", "skiros:hasA"]}, 3),
        ({"pred": "skiros:contain"}, 2), ({"pred": ["skiros:contain", "skiros:hasA"]}, 3),
        ({"subj": "-1"}, 2), ({"obj": "-1"}, 1), ({"subj": "-1", "pred": "skiros:contain"}, 1),
        ({"subj": "x-1"}, 0), ({"pred": "skiros:near"}, 0),
    ]
    for filters, count in cases:
        assert len(e.getRelations(**filters)) == count, filters
    assert e.getRelation(pred="skiros:near") is None


def test_element_setRelation_replaces_by_the_self_ends():
    """Reference §4.1a: removes getRelations(subj if "-1" else "", pred, obj if "-1" else ""), then adds."""
    def element():
        e = Element("t", "", "t-1")
        for s, p, o in (("-1", "p", "a-1"), ("-1", "p", "b-1"), ("x-1", "p", "-1"), ("x-1", "p", "y-1"),
                        ("-1", "q", "c-1")):
            e.addRelation(s, p, o)
        return e

    cases = [
        (("-1", "p", "d-1"), [("x-1", "p", "-1"), ("x-1", "p", "y-1"), ("-1", "q", "c-1"), ("-1", "p", "d-1")]),
        (("z-1", "p", "-1"), [("-1", "p", "a-1"), ("-1", "p", "b-1"), ("x-1", "p", "y-1"), ("-1", "q", "c-1"),
                              ("z-1", "p", "-1")]),
        (("1", "p", "2"), [("-1", "q", "c-1"), ("1", "p", "2")]),     # no "-1": every relation of p goes
        (("-1", "p", "-1"), [("-1", "p", "a-1"), ("-1", "p", "b-1"), ("x-1", "p", "-1"), ("x-1", "p", "y-1"),
                             ("-1", "q", "c-1"), ("-1", "p", "-1")]),  # both "-1": only ("-1", p, "-1") would go
    ]
    for args, expected in cases:
        e = element()
        e.setRelation(*args)
        assert [(r["src"], r["type"], r["dst"]) for r in e.getRelations()] == expected, args


def test_element_hasRelation():
    e = Element("t", "", "t-1")
    e.addRelation("-1", "p", "a-1")
    e.addRelation("t-1", "q", "b-1")
    e.addRelation("c-1", "r", "t-1", False)
    cases = [
        (("-1", "p", "a-1"), True),
        (("-1", "q", "b-1"), True),               # "-1" tried as the own id (the original)
        (("", "q", "b-1"), True),                 # so is an empty subject
        (("c-1", "r", "-1", False), True),        # and a "-1" object
        (("c-1", "r", "-1"), False),              # the state must match
        (("t-1", "p", "a-1"), True),              # extension: stored as "-1", asked with the id
        (("-1", "p", "a-1", True, True), False),  # the abstract flag must match
        (("-1", "p", "z-1"), False),
    ]
    for args, expected in cases:
        assert e.hasRelation(*args) is expected, args


def test_element_addRelation_ends():
    e = Element("t", "", "t-1")
    for bad in (3, None, ["a"], 1.5):
        with pytest.raises(ValueError, match="relation end"):
            e.addRelation("-1", "p", bad)
        with pytest.raises(ValueError, match="relation end"):
            e.addRelation(bad, "p", "-1")
    e.addRelation("-1", "p", Element("skiros:Box"))                  # without id: a local relation
    e.addRelation("-1", "p", Element("skiros:Box", "", "skiros:Box-2"))
    assert [r["dst"] for r in e.getRelations()] == ["skiros:Box-2"] and len(e._local_relations) == 1


def test_element_removeRelation2_logs_when_absent(errors):
    e = Element("t", "", "t-1")
    e.addRelation("-1", "p", "a-1")
    e.removeRelation2("-1", "p", "a-1", False)
    assert e.getRelations() and len(errors()) == 1
    e.removeRelation2("-1", "p", "a-1")
    assert e.getRelations() == []


def test_element_printState_exact_text():
    e = Element("skiros:Product", "cup")
    assert e.printState() == "skiros:Product-cup"
    e.id = "skiros:Product-3"
    e.setProperty("skiros:Size", 2)
    e.setProperty("skiros:Tags", str)
    e.addRelation("-1", "skiros:contain", "skiros:Part-1", False)
    rel = "{'src': '-1', 'type': 'skiros:contain', 'dst': 'skiros:Part-1', 'state': False, 'abstract': False}"
    cases = [
        ({}, "skiros:Product-3-cup"),
        ({"verbose": True}, f"skiros:Product-3-cup\nskiros:Size:[2]\nskiros:Tags:[]\n{rel}"),
        ({"verbose": True, "filter": "skiros:Tags"}, f"skiros:Product-3-cup\nskiros:Tags:[]\n{rel}"),
        ({"verbose": False, "filter": "skiros:Tags"}, "skiros:Product-3-cup"),
    ]
    for kwargs, text in cases:
        assert e.printState(**kwargs) == text
    assert repr(e) == "skiros:Product-3-cup"


# --- §4.2 serialization ---------------------------------------------------------------------------
class Point:
    def __init__(self, x):
        self.x = x


def test_original_registration_signatures_and_params_encoder():
    utils.registerClass("conformance::Point", Point, lambda encoder, p: {"x": p.x}, lambda d: Point(d["x"]))
    assert utils.getStrFromType(Point) == "conformance::Point"
    assert utils.getTypeFromStr("float") == 0.0 and isinstance(utils.getTypeFromStr("skiros_wm::Element"), Element)
    holder = {"p": Point(3), "e": Element("skiros:Box", "b"), "o": object()}
    data = json.loads(json.dumps(holder, cls=utils.ParamsEncoder))     # the original's json.dumps recipe
    assert data["p"] == {"x": 3} and data["e"]["type"] == "skiros:Box" and data["o"] == "NotSerializable"
    back = utils.deserializeParam(utils.serializeParam(Param("P", "", [Point(1), Point(2)], ParamTypes.Optional)))
    assert back.dataType() is Point and [p.x for p in back.values] == [1, 2]


def test_original_helpers():
    p = Param("Duration", "s", 2.0, ParamTypes.Required)
    text = json.dumps(utils.encodeParam(utils.ParamsEncoder(), p))
    cases = [utils.decodeParam(text), utils.decodeParam(json.loads(text))]
    for back in cases:
        assert (back.key, back.values, back.paramType) == ("Duration", [2.0], ParamTypes.Required)
    prop = utils.decodeProperty(json.dumps(utils.encodeProperty(None, Property("k", [1, 2]))))
    assert state(prop) == (int, [1, 2])
    e = utils.decodeElement(json.dumps(utils.encodeElement(None, Element("skiros:Box", "b", "skiros:Box-1"))))
    assert (e.type, e.label, e.id) == ("skiros:Box", "b", "skiros:Box-1")
    assert utils.decode([1, 2], "float") == [1.0, 2.0]
    assert utils.defaultDecoder({"a": 1}) == {"a": 1}


@pytest.mark.parametrize("text,expected", [('{"a": ["b"]}', {"a": ["b"]}), ("[1, 2]", [1, 2]), ("{oops", None),
                                           ("", None), (None, None)])
def test_json_loads_byteified_returns_none_on_bad_json(text, expected):
    assert utils.json_loads_byteified(text) == expected


def test_json_load_byteified(tmp_path):
    good, bad = tmp_path / "good.json", tmp_path / "bad.json"
    good.write_text('{"k": [1]}')
    bad.write_text("{nope")
    with open(good) as g, open(bad) as b:
        assert utils.json_load_byteified(g) == {"k": [1]} and utils.json_load_byteified(b) is None


def test_relation_flags_through_messages_and_json():
    e = Element("t", "", "t-1")
    e.addRelation("-1", "p", "a-1", False, True)
    assert utils.msg2element(utils.element2msg(e)).getRelations() == [
        {"src": "-1", "type": "p", "dst": "a-1", "state": True, "abstract": False}]   # flags are lost (§4.2)
    assert utils.json2element(utils.element2json(e)).getRelations() == e.getRelations()  # JSON keeps them
    assert utils.makeRelation("a", "p", "b") == {"src": "a", "type": "p", "dst": "b"}


def test_empty_values_give_a_type_only_param_or_property():
    param = utils.deserializeParam(msgs.Param(param='{"key": "K", "description": "", "specType": 1, '
                                                   '"type": "dict", "values": []}'))
    assert state(param) == (dict, []) and param.paramType is ParamTypes.Optional
    props = utils.deserializePropertyMap([msgs.Property(key="k", dataValue="[]", dataType="float")])
    assert state(props["k"]) == (float, [])
