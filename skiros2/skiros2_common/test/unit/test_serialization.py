"""JSON and message (de)serialization of params, properties, elements, relations (reference §4.2)."""

import json
from collections import OrderedDict

import pytest

import skiros2_common.ros.utils as utils
import skiros2_msgs.msg as msgs
from skiros2_common.core.params import Param, ParamHandler, ParamTypes
from skiros2_common.core.property import Property
from skiros2_common.core.world_element import Element
from skiros2_common.ros.utils import DeserializationError


def rich_element():
    e = Element("skiros:Product", "cup", "skiros:Product-3")
    e.setProperty("skiros:Size", 0.25)
    e.setProperty("skiros:Count", 4)
    e.setProperty("skiros:Tags", ["red", "small", "ceramic"])
    e.setProperty("skiros:Graspable", True)
    e.setProperty("skiros:Info", {"maker": "x", "dims": [1, 2]})
    e.setProperty("skiros:Corners", [[0, 0], [1, 1]])
    e.setProperty("skiros:Empty", None)
    e.addRelation("-1", "skiros:contain", "skiros:Part-1")
    e.addRelation("skiros:Location-2", "skiros:contain", "-1", False)
    e.addRelation("-1", "skiros:hasA", "Other", True, True)
    return e


def props_of(e):
    return {p.key: (p.dataType(), list(p.values)) for p in e.properties}


def rels_of(e):
    return [(r["src"], r["type"], r["dst"], r["state"], r["abstract"]) for r in e.getRelations()]


def roundtrip_param(p):
    msg = utils.serializeParam(p)
    assert isinstance(msg, msgs.Param)
    return utils.deserializeParam(msg)


# --- params ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("value,pytype", [
    (1.5, float), ([1.0, 2.5], float), (3, int), ("text", str), (["a", "b"], str), (True, bool), ([False, True], bool),
    ({"a": 1, "b": [1, 2]}, dict), ([[1, 2], [3]], list),
])
def test_param_roundtrip(value, pytype):
    p = Param("K", "a description", value, ParamTypes.Optional)
    back = roundtrip_param(p)
    assert back.key == "K" and back.description == "a description"
    assert back.paramType is ParamTypes.Optional
    assert back.dataType() is pytype
    assert back.values == p.values
    assert all(type(v) is pytype for v in back.values)


@pytest.mark.parametrize("ptype", list(ParamTypes))
def test_param_type_roundtrip(ptype):
    assert roundtrip_param(Param("K", "", 1, ptype)).paramType is ptype


@pytest.mark.parametrize("pytype", [str, float, int, bool, dict, list, Element])
def test_type_only_param_roundtrip(pytype):
    back = roundtrip_param(Param("K", "", pytype, ParamTypes.Required))
    assert back.dataType() is pytype and back.values == []


def test_element_param_roundtrip():
    e1, e2 = rich_element(), Element("skiros:Product", "template")
    back = roundtrip_param(Param("Objects", "", [e1, e2], ParamTypes.Inferred))
    assert back.dataType() is Element and len(back.values) == 2
    b1, b2 = back.values
    assert (b1.id, b1.type, b1.label) == ("skiros:Product-3", "skiros:Product", "cup")
    assert props_of(b1) == props_of(e1)
    assert rels_of(b1) == rels_of(e1)       # JSON keeps the relation flags
    assert (b2.id, b2.label) == ("", "template") and b2.isAbstract()


def test_param_wire_json_fields():
    data = json.loads(utils.serializeParam(Param("Duration", "secs", 2.0, ParamTypes.Inferred)).param)
    assert data == {"key": "Duration", "description": "secs", "specType": 2, "type": "float", "values": [2.0]}
    assert json.loads(utils.serializeParam(Param("D", "", dict, ParamTypes.Required)).param)["type"] == "dict"
    assert json.loads(utils.serializeParam(Param("B", "", True, ParamTypes.Optional)).param)["specType"] == 1


def test_element_wire_json_fields():
    data = json.loads(utils.serializeParam(Param("Obj", "", rich_element(), ParamTypes.Required)).param)
    assert data["type"] == "skiros_wm::Element"
    (e,) = data["values"]
    assert set(e) == {"id", "label", "type", "last_update", "properties", "relations"}
    assert e["last_update"] == 0.0 and e["id"] == "skiros:Product-3"
    assert e["properties"]["skiros:Tags"] == {"key": "skiros:Tags", "type": "str", "values": ["red", "small", "ceramic"]}
    assert e["properties"]["skiros:Size"]["type"] == "float"
    assert e["properties"]["skiros:Info"]["type"] == "dict"
    assert e["relations"][1] == {"src": "skiros:Location-2", "type": "skiros:contain", "dst": "-1",
                                 "state": False, "abstract": False}


def test_decodes_hand_written_original_json():
    msg = msgs.Param(param='{"key": "Duration", "description": "", "specType": 0, "type": "float", "values": [1]}')
    p = utils.deserializeParam(msg)
    assert p.values == [1.0] and isinstance(p.value, float) and p.paramType is ParamTypes.Required
    text = json.dumps({"key": "Obj", "description": "", "specType": 2, "type": "skiros_wm::Element", "values": [
        {"id": "skiros:Box-1", "label": "box", "type": "skiros:Box",
         "properties": {"skiros:Size": {"key": "skiros:Size", "type": "float", "values": [1, 2]}},
         "relations": [{"src": "-1", "type": "skiros:contain", "dst": "skiros:Part-4"}]}]})
    e = utils.deserializeParam(msgs.Param(param=text)).value
    assert e.id == "skiros:Box-1" and e.getProperty("skiros:Size").values == [1.0, 2.0]
    assert e.hasRelation("-1", "skiros:contain", "skiros:Part-4")


def test_not_serializable_values():
    class Opaque:
        pass
    p = Param("D", "", {"k": Opaque(), "n": 1}, ParamTypes.Required)
    data = json.loads(utils.serializeParam(p).param)
    assert data["values"] == [{"k": "NotSerializable", "n": 1}]      # the part JSON cannot carry, as the original
    assert roundtrip_param(p).values == [{"k": "NotSerializable", "n": 1}]
    whole = Param("O", "", [Opaque()], ParamTypes.Required)
    assert json.loads(utils.serializeParam(whole).param)["values"] == ["NotSerializable"]


def test_param_map_roundtrip():
    ph = ParamHandler()
    ph.addParam("A", 1.0, ParamTypes.Required)
    ph.addParam("Obj", rich_element(), ParamTypes.Inferred)
    ph.addParam("Out", str, ParamTypes.Optional)
    msgs_list = utils.serializeParamMap(ph)
    assert [type(m) for m in msgs_list] == [msgs.Param] * 3
    assert len(utils.serializeParamMap(ph.getParamMap())) == 3
    back = utils.deserializeParamMap(msgs_list)
    assert list(back) == ["A", "Obj", "Out"]
    assert back["A"].values == [1.0] and back["Out"].values == [] and back["Out"].dataType() is str
    assert back["Obj"].value.getProperty("skiros:Tags").values == ["red", "small", "ceramic"]
    assert ParamHandler(back).getParamValue("Obj").id == "skiros:Product-3"


# --- properties -----------------------------------------------------------------------------------
def test_property_map_roundtrip():
    props = {"skiros:Size": Property("skiros:Size", [1.0, 2.0]), "skiros:Name": Property("skiros:Name", "x"),
             "skiros:Flag": Property("skiros:Flag", False), "skiros:Info": Property("skiros:Info", {"a": [1]}),
             "skiros:Grid": Property("skiros:Grid", [[1], [2, 3]]), "skiros:None": Property("skiros:None", int)}
    out = utils.serializePropertyMap(props)
    assert [type(m) for m in out] == [msgs.Property] * len(props)
    m = out[0]
    assert (m.key, m.dataType, json.loads(m.dataValue)) == ("skiros:Size", "float", [1.0, 2.0])
    back = utils.deserializePropertyMap(out)
    assert {k: (p.dataType(), p.values) for k, p in back.items()} == {
        k: (p.dataType(), p.values) for k, p in props.items()}
    assert len(utils.serializePropertyMap(list(props.values()))) == len(props)


def test_property_json_helpers():
    data = utils.property2json(Property("skiros:Size", [1.0, 2.0]))
    assert data == {"key": "skiros:Size", "type": "float", "values": [1.0, 2.0]}
    assert utils.json2property(data).values == [1.0, 2.0]


# --- elements and messages ------------------------------------------------------------------------
def test_element_msg_roundtrip():
    e = rich_element()
    m = utils.element2msg(e)
    assert isinstance(m, msgs.WmElement)
    assert (m.id, m.type, m.label) == ("skiros:Product-3", "skiros:Product", "cup")
    assert {p.key for p in m.properties} == set(e.available_properties)
    assert [(r.subjectId, r.predicate, r.objectId) for r in m.relations] == [
        ("-1", "skiros:contain", "skiros:Part-1"), ("skiros:Location-2", "skiros:contain", "-1"),
        ("-1", "skiros:hasA", "Other")]
    m = msgs.WmElement().__class__().deserialize(_wire(m))    # through the real ROS wire format
    back = utils.msg2element(m)
    assert (back.id, back.type, back.label) == (e.id, e.type, e.label)
    assert props_of(back) == props_of(e)              # multi-valued, dict and list values kept
    assert rels_of(back) == [("-1", "skiros:contain", "skiros:Part-1", True, False),
                             ("skiros:Location-2", "skiros:contain", "-1", True, False),   # flags not carried
                             ("-1", "skiros:hasA", "Other", True, False)]


def _wire(message):
    from io import BytesIO
    buf = BytesIO()
    message.serialize(buf)
    return buf.getvalue()


def test_element_msg_leaves_local_relations_out():
    e = Element("skiros:Location", "", "skiros:Location-1")
    e.addRelation("-1", "skiros:contain", Element("skiros:Product"))
    assert utils.element2msg(e).relations == []


def test_element_json_helpers():
    e = rich_element()
    data = utils.element2json(e)
    back = utils.json2element(json.loads(json.dumps(data)))
    assert props_of(back) == props_of(e) and rels_of(back) == rels_of(e)


def test_relation_helpers():
    assert utils.makeRelation("a-1", "skiros:contain", "b-2") == {"src": "a-1", "type": "skiros:contain", "dst": "b-2"}
    m = utils.makeRelationMsg("a-1", "skiros:contain", "b-2")
    assert isinstance(m, msgs.Relation) and (m.subjectId, m.predicate, m.objectId) == ("a-1", "skiros:contain", "b-2")
    assert utils.msg2relation(m) == {"src": "a-1", "type": "skiros:contain", "dst": "b-2"}
    r = utils.relation2msg({"src": "x-1", "type": "skiros:hasA", "dst": "y-2", "state": False, "abstract": True})
    assert (r.subjectId, r.predicate, r.objectId) == ("x-1", "skiros:hasA", "y-2")
    s = utils.makeStatementMsg("a-1", "skiros:contain", "b-2", False)
    assert isinstance(s, msgs.Statement) and s.value is False and s.relation.objectId == "b-2"


# --- type names and registration ------------------------------------------------------------------
def test_type_names():
    assert utils.type2str(Element) == "skiros_wm::Element"
    assert utils.type2str(Param) == "skiros_wm::Param"
    assert utils.type2str(Property) == "skiros_wm::Property"
    assert [utils.type2str(t) for t in (str, float, int, bool, dict, list)] == ["str", "float", "int", "bool",
                                                                                 "dict", "list"]
    assert utils.str2type("skiros_wm::Element") is Element
    assert utils.str2type("float") is float and utils.str2type("unicode") is str
    with pytest.raises(DeserializationError, match="unknown type name 'collections.OrderedDict'"):
        utils.str2type("collections.OrderedDict")           # never imported
    assert utils.type2str(OrderedDict) == "dict"            # a subclass of a builtin is sent as the builtin


def test_registered_class_roundtrip():
    class Pose:
        def __init__(self, x, y):
            self.x, self.y = x, y
    utils.registerClass("test::Pose", Pose, lambda _enc, p: {"x": p.x, "y": p.y}, lambda d: Pose(d["x"], d["y"]))
    back = roundtrip_param(Param("P", "", Pose(1, 2), ParamTypes.Required))
    assert back.dataType() is Pose and (back.value.x, back.value.y) == (1, 2)
    assert json.loads(utils.serializeParam(Param("P", "", Pose(1, 2), ParamTypes.Required)).param)["type"] == "test::Pose"


def test_json_loads_byteified():
    assert utils.json_loads_byteified('{"a": ["b"]}') == {"a": ["b"]}


# --- errors at the boundary -----------------------------------------------------------------------
BAD_PARAMS = [
    "{not json",
    "",
    "[1, 2]",
    '"a string"',
    '{"description": "", "specType": 0, "type": "float", "values": []}',                   # no key
    '{"key": "K", "specType": 0, "values": []}',                                            # no type
    '{"key": "K", "specType": 0, "type": "NoSuchType", "values": []}',
    '{"key": "K", "specType": 0, "type": "os.path", "values": []}',                         # not a type
    '{"key": "K", "specType": 7, "type": "float", "values": []}',
    '{"key": "K", "specType": 0, "type": "float", "values": ["abc"]}',
    '{"key": "K", "specType": 0, "type": "float", "values": 5}',
    '{"key": "K", "specType": 0, "type": "skiros_wm::Element", "values": [{"id": "x-1"}]}',  # element without type
    '{"key": "K", "specType": 0, "type": "skiros_wm::Element", "values": [7]}',
    '{"key": "K", "specType": 0, "type": "skiros_wm::Element", "values": [{"type": "t", "properties": []}]}',
    '{"key": "K", "specType": 0, "type": "skiros_wm::Element", "values": [{"type": "t", "relations": 3}]}',
    '{"key": "K", "specType": 0, "type": "skiros_wm::Element", "values": [{"type": "t", "relations": [{"src": "a"}]}]}',
    '{"key": "K", "specType": 0, "type": "skiros_wm::Element", "values": [{"type": "t", "properties": '
    '{"p": {"key": "p", "type": "int", "values": 1}}}]}',
    '{"key": "K", "specType": 0, "type": "skiros_wm::Element", "values": [{"type": "t", "properties": '
    '{"p": {"key": "p", "type": "Nope", "values": []}}}]}',
]


@pytest.mark.parametrize("text", BAD_PARAMS)
def test_bad_param_message_raises_deserialization_error(text):
    with pytest.raises(DeserializationError) as info:
        utils.deserializeParam(msgs.Param(param=text))
    assert isinstance(info.value, ValueError)
    assert str(info.value)


@pytest.mark.parametrize("key,value,dtype", [("p", "{bad", "float"), ("p", "3.0", "float"), ("p", '["x"]', "float"),
                                             ("p", "[1]", "NoSuchType"), ("p", '{"a": 1}', "dict")])
def test_bad_property_message_raises(key, value, dtype):
    with pytest.raises(DeserializationError, match="p|NoSuchType"):
        utils.deserializePropertyMap([msgs.Property(key=key, dataValue=value, dataType=dtype)])


def test_bad_element_message_raises():
    m = msgs.WmElement(id="t-1", type="t", label="", properties=[msgs.Property(key="p", dataValue="[1", dataType="int")])
    with pytest.raises(DeserializationError, match="p"):
        utils.msg2element(m)


def test_unknown_type_name_raises():
    with pytest.raises(DeserializationError, match="NoSuchType"):
        utils.str2type("NoSuchType")
    with pytest.raises(DeserializationError):
        utils.str2type("print")    # a builtin, but not a type
