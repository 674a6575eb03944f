"""JSON and ROS message (de)serialization of params, properties, elements and relations.

Wire formats are the original SkiROS2's, so its clients and ``rosservice call`` recipes work:

- Param (``skiros2_msgs/Param.param``): ``{"key", "description", "specType": 0|1|2, "type", "values"}``
- Element: ``{"id", "label", "type", "last_update", "properties": {key: {"key", "type", "values"}},
  "relations": [{"src", "type", "dst", "state", "abstract"}]}``
- Property message: ``key``, ``dataValue`` (JSON list of values), ``dataType`` (type name).

Type names: ``skiros_wm::Element``, ``skiros_wm::Param``, ``skiros_wm::Property``, builtin names
(``str``, ``float``, ``int``, ``bool``, ``dict``, ``list``) and classes registered with ``registerClass``.
Malformed input raises DeserializationError, which says what was wrong.
"""

import builtins
import json
import pydoc

import skiros2_msgs.msg as msgs
from skiros2_common.core import world_element
from skiros2_common.core.params import Param, ParamTypes
from skiros2_common.core.property import Property
from skiros2_common.core.world_element import Element

NOT_SERIALIZABLE = "NotSerializable"


class DeserializationError(ValueError):
    """A JSON text or message that does not decode into params, properties or elements."""


_ctypes = {}      # python type -> type name
_classes = {}     # type name -> python type
_encoders = {}    # python type -> fn(obj) -> JSON-able
_decoders = {}    # type name -> fn(JSON value) -> obj
_BUILTIN_NAMES = {"str": str, "unicode": str, "float": float, "int": int, "long": int, "bool": bool,
                  "dict": dict, "list": list, "tuple": tuple, "NoneType": type(None)}


def registerCtype(name, cls):
    """Sets the wire type name of a class."""
    _ctypes[cls] = name
    _classes[name] = cls


def registerEncoder(cls, encoder):
    """``encoder(obj)`` turns instances of ``cls`` into JSON-able data."""
    _encoders[cls] = encoder


def registerDecoder(name, decoder):
    """``decoder(data)`` rebuilds an object of wire type ``name``."""
    _decoders[name] = decoder


def registerClass(cls, encoder, decoder, name=None):
    """Registers a class with its wire name (default: the class name), encoder and decoder."""
    name = name or cls.__name__
    registerCtype(name, cls)
    registerEncoder(cls, encoder)
    registerDecoder(name, decoder)


def type2str(cls):
    """The wire name of a type."""
    return _ctypes.get(cls, cls.__name__)


def str2type(name):
    """The type of a wire name.

    Raises:
        DeserializationError: the name is not a known type.
    """
    if name in _classes:
        return _classes[name]
    if name in _BUILTIN_NAMES:
        return _BUILTIN_NAMES[name]
    located = pydoc.locate(name) if "." in name else getattr(builtins, name, None)
    if isinstance(located, type):
        return located
    raise DeserializationError(f"unknown type name '{name}' (known: {sorted(set(_classes) | set(_BUILTIN_NAMES))})")


def _encode_value(value):
    encoder = _encoders.get(type(value))
    if encoder is not None:
        return encoder(value)
    if isinstance(value, (str, bool, int, float)) or value is None:
        return value
    if isinstance(value, (dict, list, tuple)):
        try:
            json.dumps(value)
            return value
        except (TypeError, ValueError):
            return NOT_SERIALIZABLE
    return NOT_SERIALIZABLE


def _decode_values(values, cls, name, what):
    """Decodes a JSON list of values of wire type ``name``; NotSerializable placeholders are dropped."""
    if not isinstance(values, list):
        raise DeserializationError(f"{what}: 'values' must be a JSON list, got {str(values)[:200]}")
    try:
        return [v for v in (_decode_value(x, cls, name) for x in values) if v is not None]
    except DeserializationError as e:
        raise DeserializationError(f"{what}: {e}") from None


def _decode_value(data, cls, name):
    decoder = _decoders.get(name)
    if decoder is not None:
        return decoder(data)
    if cls is float and isinstance(data, (int, float)) and not isinstance(data, bool):
        return float(data)
    if cls is tuple and isinstance(data, list):
        return tuple(data)
    if isinstance(data, cls):
        return data
    if data == NOT_SERIALIZABLE:
        return None
    raise DeserializationError(f"value {data!r} is not a {name}")


def _loads(text, what):
    try:
        return json.loads(text)
    except (TypeError, ValueError) as e:
        raise DeserializationError(f"{what} is not valid JSON ({e}): {str(text)[:200]!r}") from None


def _field(data, key, what):
    try:
        return data[key]
    except (KeyError, TypeError):
        raise DeserializationError(f"{what} lacks the field '{key}': {str(data)[:200]}") from None


json_loads_byteified = json.loads
"""Kept for libraries written for Python 2 (strings are str in Python 3)."""


# --- properties ---------------------------------------------------------------------------------
def property2json(prop):
    return {"key": prop.key, "type": type2str(prop.dataType()), "values": [_encode_value(v) for v in prop.values]}


def json2property(data):
    key = _field(data, "key", "property")
    name = _field(data, "type", f"property {key}")
    cls = str2type(name)
    prop = Property(key, cls)
    prop.setValues(_decode_values(_field(data, "values", f"property {key}"), cls, name, f"property {key}"))
    return prop


def serializePropertyMap(props):
    """{key: Property} or [Property] -> [skiros2_msgs/Property]."""
    items = props.values() if isinstance(props, dict) else props
    return [msgs.Property(key=p.key, dataValue=json.dumps([_encode_value(v) for v in p.values]),
                          dataType=type2str(p.dataType())) for p in items]


def deserializePropertyMap(messages):
    """[skiros2_msgs/Property] -> {key: Property}."""
    result = {}
    for m in messages:
        cls = str2type(m.dataType)
        values = _loads(m.dataValue, f"property {m.key}")
        if not isinstance(values, list):
            raise DeserializationError(f"property {m.key}: dataValue must be a JSON list, got {m.dataValue[:200]!r}")
        prop = Property(m.key, cls)
        prop.setValues(_decode_values(values, cls, m.dataType, f"property {m.key}"))
        result[m.key] = prop
    return result


# --- relations ----------------------------------------------------------------------------------
def makeRelation(subj, pred, obj):
    return {"src": subj, "type": pred, "dst": obj}


def makeRelationMsg(subj, pred, obj):
    return msgs.Relation(subjectId=subj, predicate=pred, objectId=obj)


def makeStatementMsg(subj, pred, obj, value):
    return msgs.Statement(relation=makeRelationMsg(subj, pred, obj), value=value)


def relation2msg(relation):
    return makeRelationMsg(relation["src"], relation["type"], relation["dst"])


def msg2relation(msg):
    return makeRelation(msg.subjectId, msg.predicate, msg.objectId)


# --- elements -----------------------------------------------------------------------------------
def element2json(element):
    return {
        "id": element.id, "label": element.label, "type": element.type, "last_update": 0.0,
        "properties": {p.key: property2json(p) for p in element.properties},
        "relations": [dict(r) for r in element.getRelations()],
    }


def json2element(data):
    if not isinstance(data, dict):
        raise DeserializationError(f"an element must be a JSON object, got {str(data)[:200]}")
    e = Element(_field(data, "type", "element"), data.get("label", ""), data.get("id", ""))
    props = data.get("properties", {})
    if not isinstance(props, dict):
        raise DeserializationError(f"element {e.id or e.type}: 'properties' must be an object")
    for p in props.values():
        prop = json2property(p)
        e._properties[prop.key] = prop
    relations = data.get("relations", [])
    if not isinstance(relations, list):
        raise DeserializationError(f"element {e.id or e.type}: 'relations' must be a list")
    for r in relations:
        e.addRelation(_field(r, "src", "relation"), _field(r, "type", "relation"), _field(r, "dst", "relation"),
                      r.get("state", True), r.get("abstract", False))
    return e


def element2msg(element):
    """Element -> skiros2_msgs/WmElement (relation state/abstract flags and local relations are not carried)."""
    return msgs.WmElement(id=element.id, type=element.type, label=element.label,
                          properties=serializePropertyMap(element._properties),
                          relations=[relation2msg(r) for r in element.getRelations()])


def msg2element(msg):
    """skiros2_msgs/WmElement -> Element."""
    e = Element(msg.type, msg.label, msg.id)
    e._properties = deserializePropertyMap(msg.properties)
    for r in msg.relations:
        e.addRelation(r.subjectId, r.predicate, r.objectId)
    return e


# --- params -------------------------------------------------------------------------------------
def param2json(param):
    return {"key": param.key, "description": param.description, "specType": param.paramType.value - 1,
            "type": type2str(param.dataType()), "values": [_encode_value(v) for v in param.values]}


def json2param(data):
    key = _field(data, "key", "param")
    name = _field(data, "type", f"param {key}")
    cls = str2type(name)
    spec = data.get("specType", 0)
    if spec not in (0, 1, 2):
        raise DeserializationError(f"param {key}: specType must be 0, 1 or 2, got {spec!r}")
    values = _decode_values(data.get("values", []), cls, name, f"param {key}")
    return Param(key, data.get("description", ""), values if values else cls, ParamTypes(spec + 1))


def serializeParam(param):
    return msgs.Param(param=json.dumps(param2json(param)))


def deserializeParam(msg):
    return json2param(_loads(msg.param, "param message"))


def serializeParamMap(params):
    """{key: Param} (or a ParamHandler) -> [skiros2_msgs/Param]."""
    items = params.values() if hasattr(params, "values") else params
    return [serializeParam(p) for p in items]


def deserializeParamMap(messages):
    """[skiros2_msgs/Param] -> {key: Param}."""
    result = {}
    for m in messages:
        p = deserializeParam(m)
        result[p.key] = p
    return result


registerClass(Element, element2json, json2element, "skiros_wm::Element")
registerClass(Param, param2json, json2param, "skiros_wm::Param")
registerClass(Property, property2json, json2property, "skiros_wm::Property")


def _rosparam_reasoner_packages():
    import rospy
    if not rospy.core.is_initialized():
        return []
    try:
        return rospy.get_param("wm/reasoners_pkgs", [])
    except Exception:  # noqa: BLE001 - no master reachable: no reasoners
        return []


if world_element.reasoners.packages_source is None:
    world_element.set_reasoner_packages_source(_rosparam_reasoner_packages)
