"""JSON and ROS message (de)serialization of params, properties, elements and relations.

Wire formats are the original SkiROS2's, so its clients and ``rosservice call`` recipes work:

- Param (``skiros2_msgs/Param.param``): ``{"key", "description", "specType": 0|1|2, "type", "values"}``
- Element: ``{"id", "label", "type", "last_update", "properties": {key: {"key", "type", "values"}},
  "relations": [{"src", "type", "dst", "state", "abstract"}]}``
- Property message: ``key``, ``dataValue`` (JSON list of values), ``dataType`` (type name).

Type names are resolved only through the registry of :mod:`skiros2_common.core.type_registry` (builtins,
``skiros_wm::Element``/``Param``/``Property``, and classes registered with ``registerClass``/``registerCtype``):
nothing is ever imported because of a name a message carries. Malformed input, an unknown type name included,
raises DeserializationError, which says what was wrong.

The original's helper names are kept for libraries that use them: ``ParamsEncoder`` (``json.dumps(obj,
cls=ParamsEncoder)``), ``encodeParam``/``decodeParam``, ``encodeProperty``/``decodeProperty``,
``encodeElement``/``decodeElement``, ``getStrFromType``/``getTypeFromStr``, ``decode``, ``json_load_byteified``.
"""

import json

import skiros2_msgs.msg as msgs
from skiros2_common.core import world_element
from skiros2_common.core.params import Param, ParamTypes
from skiros2_common.core.property import Property
from skiros2_common.core.type_registry import DeserializationError, types
from skiros2_common.core.world_element import Element

NOT_SERIALIZABLE = "NotSerializable"
"""What a value that JSON cannot carry is sent as (the original's placeholder)."""

__all__ = [
    "NOT_SERIALIZABLE", "DeserializationError", "ParamsEncoder", "decode", "decodeElement", "decodeParam",
    "decodeProperty", "defaultDecoder", "deserializeParam", "deserializeParamMap", "deserializePropertyMap",
    "element2json", "element2msg", "encodeElement", "encodeParam", "encodeProperty", "getStrFromType",
    "getTypeFromStr", "json2element", "json2param", "json2property", "json_load_byteified", "json_loads_byteified",
    "makeRelation", "makeRelationMsg", "makeStatementMsg", "msg2element", "msg2relation", "param2json",
    "property2json", "registerClass", "registerCtype", "registerDecoder", "registerEncoder", "relation2msg",
    "serializeParam", "serializeParamMap", "serializePropertyMap", "str2type", "to_json_data", "type2str",
]


# --- type registration (the original's functions) -------------------------------------------------
def registerDecoder(name, func):
    """``func(data)`` rebuilds an object from the JSON data of a value of wire type ``name``."""
    types.add_decoder(name, func)


def registerEncoder(ctype, func):
    """``func(encoder, obj)`` turns an instance of ``ctype`` into JSON-able data (``encoder`` is a
    :class:`ParamsEncoder`: ``encoder.default(v)`` encodes a nested registered object)."""
    types.add_encoder(ctype, func)


def registerClass(name, class_type, encoder=None, decoder=None):
    """Registers a class: values of ``class_type`` are sent with type name ``name``, and the name decodes to it.

    Args:
        name: the wire type name, e.g. ``"my_lib::Pose"``.
        class_type: the class.
        encoder: ``encoder(json_encoder, obj)`` -> JSON-able data; None: instances must be JSON-able as they are.
        decoder: ``decoder(data)`` -> instance; None: the JSON data must already be an instance (a str, a dict ...).

    Register in every process that decodes such values (the skill manager imports the library; the world model
    server and other clients do not). Names are never imported: an unregistered name is refused.
    """
    types.bind(name, class_type)
    if encoder is not None:
        types.add_encoder(class_type, encoder)
    if decoder is not None:
        types.add_decoder(name, decoder)


def registerCtype(name, class_type):
    """Sends ``class_type`` under the type name ``name``, which may already stand for a registered class
    (``registerClass("std::string", unicode); registerCtype("std::string", str)``); else it decodes to
    ``class_type``. A class that has a wire name already (builtins included) keeps it."""
    types.bind(name, class_type, shared_name=True)


def defaultDecoder(obj):
    """The identity: the original's default decoder."""
    return obj


def type2str(cls):
    """The wire name of a type."""
    return types.name_of(cls)


def str2type(name):
    """The type of a wire name.

    Raises:
        DeserializationError: the name is not registered (it is never imported).
    """
    return types.type_of(name)


getStrFromType = type2str


def getTypeFromStr(name):
    """An instance of the type of a wire name (the original's helper).

    Raises:
        DeserializationError: the name is not registered.
    """
    return str2type(name)()


# --- values -----------------------------------------------------------------------------------------
class ParamsEncoder(json.JSONEncoder):
    """JSON encoder for registered classes (Element, Param, Property, SkillHolder ...); anything else JSON
    cannot carry becomes ``"NotSerializable"``. ``json.dumps(obj, cls=ParamsEncoder)`` as in the original."""

    def default(self, o):
        encoder = types.encoder_for(type(o))
        if encoder is not None:
            return encoder(self, o)
        return NOT_SERIALIZABLE


_ENCODER = ParamsEncoder()
_NATIVE = (str, float, int, bool, type(None))


def _json_key(key):
    """A dict key as JSON writes it (``1`` -> ``"1"``, True -> ``"true"``), or None when JSON has no key for it."""
    if isinstance(key, str):
        return key
    if key is None or isinstance(key, (bool, int, float)):
        return json.dumps(key)
    return None


def to_json_data(value):
    """``value`` as JSON-able data: registered classes through their encoders, lists, tuples and dicts item by
    item, and each part JSON cannot carry (an object, a dict with such keys) as ``"NotSerializable"``."""
    if type(value) in _NATIVE:
        return value
    encoder = types.encoder_for(type(value))
    if encoder is not None:
        return to_json_data(encoder(_ENCODER, value))
    if isinstance(value, _NATIVE):
        return value
    if isinstance(value, (list, tuple)):
        return [to_json_data(v) for v in value]
    if isinstance(value, dict):
        data = {}
        for k, v in value.items():
            key = _json_key(k)
            if key is None:
                return NOT_SERIALIZABLE
            data[key] = to_json_data(v)
        return data
    return NOT_SERIALIZABLE


def _encode_values(values):
    encoded = []
    for v in values:
        try:
            encoded.append(to_json_data(v))
        except RecursionError:  # a value that contains itself
            encoded.append(NOT_SERIALIZABLE)
    return encoded


def _decode_value(data, cls, name, decoder):
    """One value of wire type ``name`` (type ``cls``, decoded by ``decoder`` if not None), or None for a
    NotSerializable placeholder."""
    if decoder is not None:
        try:
            value = decoder(data)
        except DeserializationError:
            raise
        except Exception as e:  # noqa: BLE001 - a library's decoder: any failure is malformed input
            raise DeserializationError(f"a {name} value does not decode ({type(e).__name__}: {e}): "
                                       f"{str(data)[:200]}") from None
    else:
        value = data
    if cls is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if cls is tuple and isinstance(value, list):
        return tuple(value)
    if isinstance(value, cls):
        return value
    if data == NOT_SERIALIZABLE:
        return None
    raise DeserializationError(f"value {str(data)[:200]} is not a {name}")


def _decode_values(values, cls, name, what):
    """Decodes a JSON list of values of wire type ``name``; NotSerializable placeholders are dropped."""
    if not isinstance(values, list):
        raise DeserializationError(f"{what}: 'values' must be a JSON list, got {str(values)[:200]}")
    decoder = types.decoder_for(name)
    try:
        return [v for v in (_decode_value(x, cls, name, decoder) for x in values) if v is not None]
    except DeserializationError as e:
        raise DeserializationError(f"{what}: {e}") from None


def decode(values, data_type):
    """The values of a JSON list, decoded as wire type ``data_type`` (the original's helper).

    Raises:
        DeserializationError: an unknown type name or a value that is not of the type.
    """
    return _decode_values(values, str2type(data_type), data_type, f"values of type {data_type}")


def _loads(text, what):
    try:
        return json.loads(text)
    except (TypeError, ValueError, RecursionError) as e:
        raise DeserializationError(f"{what} is not valid JSON ({e}): {str(text)[:200]!r}") from None


def _field(data, key, what, kind=None):
    try:
        value = data[key]
    except (KeyError, TypeError, IndexError):
        raise DeserializationError(f"{what} lacks the field '{key}': {str(data)[:200]}") from None
    if kind is not None and not isinstance(value, kind):
        raise DeserializationError(f"{what}: the field '{key}' must be a {kind.__name__}, got {str(value)[:200]}")
    return value


def json_loads_byteified(json_text):
    """The data of a JSON text, or None when it is not valid JSON (the original's helper; strings are str)."""
    try:
        return json.loads(json_text)
    except (TypeError, ValueError, RecursionError):
        return None


def json_load_byteified(file_handle):
    """The data of a JSON file, or None when it is not valid JSON (the original's helper)."""
    try:
        return json.load(file_handle)
    except (TypeError, ValueError, RecursionError, OSError):
        return None


# --- properties ---------------------------------------------------------------------------------
def property2json(prop):
    """A Property as JSON-able data ``{"key", "type", "values"}``."""
    return {"key": prop.key, "type": type2str(prop.dataType()), "values": _encode_values(prop.values)}


def _property(key, name, values, what):
    if not isinstance(key, str):
        raise DeserializationError(f"{what}: the key must be a string, got {str(key)[:200]}")
    cls = str2type(name)
    prop = Property(key, cls)
    prop.setValues(_decode_values(values, cls, name, f"property {key}"))
    return prop


def json2property(data):
    """A Property from ``{"key", "type", "values"}``.

    Raises:
        DeserializationError: a missing field, an unknown type name, a value not of the type.
    """
    key = _field(data, "key", "property")
    return _property(key, _field(data, "type", f"property {key}"), _field(data, "values", f"property {key}"),
                     "property")


def encodeProperty(encoder, obj):
    """The original's encoder signature for :func:`property2json`."""
    return property2json(obj)


def decodeProperty(p):
    """:func:`json2property` of a dict or of its JSON text (the original's helper)."""
    return json2property(_loads(p, "property") if isinstance(p, (str, bytes)) else p)


def serializePropertyMap(props):
    """{key: Property} or [Property] -> [skiros2_msgs/Property]."""
    items = props.values() if isinstance(props, dict) else props
    return [msgs.Property(key=p.key, dataValue=json.dumps(_encode_values(p.values)),
                          dataType=type2str(p.dataType())) for p in items]


def deserializePropertyMap(messages):
    """[skiros2_msgs/Property] -> {key: Property}.

    Raises:
        DeserializationError: a dataValue that is not a JSON list, an unknown dataType, a value not of the type.
    """
    result = {}
    for m in messages:
        what = f"property {m.key}"
        str2type(m.dataType)  # the type name first: it is what the sender got wrong most often
        values = _loads(m.dataValue, what)
        if not isinstance(values, list):
            raise DeserializationError(f"{what}: dataValue must be a JSON list, got {m.dataValue[:200]!r}")
        result[m.key] = _property(m.key, m.dataType, values, what)
    return result


# --- relations ----------------------------------------------------------------------------------
def makeRelation(subj, pred, obj):
    """A relation dict ``{"src", "type", "dst"}`` (no state/abstract flags)."""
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
    """An Element as JSON-able data (relations with their state/abstract flags; local relations left out)."""
    return {
        "id": element.id, "label": element.label, "type": element.type, "last_update": 0.0,
        "properties": {p.key: property2json(p) for p in element.properties},
        "relations": [dict(r) for r in element.getRelations()],
    }


def json2element(data):
    """An Element from :func:`element2json`'s form.

    Raises:
        DeserializationError: not an object, a missing or malformed field, a property that does not decode.
    """
    if not isinstance(data, dict):
        raise DeserializationError(f"an element must be a JSON object, got {str(data)[:200]}")
    e = Element(_field(data, "type", "element", str), data.get("label", ""), data.get("id", ""))
    if not isinstance(e.label, str) or not isinstance(e.id, str):
        raise DeserializationError(f"element {e.type}: 'id' and 'label' must be strings")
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
        e.addRelation(_field(r, "src", "relation", str), _field(r, "type", "relation", str),
                      _field(r, "dst", "relation", str), r.get("state", True), r.get("abstract", False))
    return e


def encodeElement(encoder, obj):
    """The original's encoder signature for :func:`element2json`."""
    return element2json(obj)


def decodeElement(data):
    """:func:`json2element` of a dict or of its JSON text (the original's helper)."""
    return json2element(_loads(data, "element") if isinstance(data, (str, bytes)) else data)


def element2msg(element):
    """Element -> skiros2_msgs/WmElement (relation state/abstract flags and local relations are not carried)."""
    return msgs.WmElement(id=element.id, type=element.type, label=element.label,
                          properties=serializePropertyMap(element._properties),
                          relations=[relation2msg(r) for r in element.getRelations()])


def msg2element(msg):
    """skiros2_msgs/WmElement -> Element (relations get state True, abstract False).

    Raises:
        DeserializationError: a property that does not decode.
    """
    e = Element(msg.type, msg.label, msg.id)
    e._properties = deserializePropertyMap(msg.properties)
    for r in msg.relations:
        e.addRelation(r.subjectId, r.predicate, r.objectId)
    return e


# --- params -------------------------------------------------------------------------------------
def param2json(param):
    """A Param as JSON-able data ``{"key", "description", "specType", "type", "values"}``."""
    return {"key": param.key, "description": param.description, "specType": param.paramType.value - 1,
            "type": type2str(param.dataType()), "values": _encode_values(param.values)}


def json2param(data):
    """A Param from :func:`param2json`'s form (no values: a param of the type only).

    Raises:
        DeserializationError: a missing or malformed field, an unknown type name, a value not of the type.
    """
    key = _field(data, "key", "param", str)
    name = _field(data, "type", f"param {key}")
    cls = str2type(name)
    spec = data.get("specType", 0)
    if spec not in (0, 1, 2) or isinstance(spec, bool):
        raise DeserializationError(f"param {key}: specType must be 0, 1 or 2, got {str(spec)[:200]}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise DeserializationError(f"param {key}: 'description' must be a string")
    values = _decode_values(data.get("values", []), cls, name, f"param {key}")
    return Param(key, description, values if values else cls, ParamTypes(spec + 1))


def encodeParam(encoder, obj):
    """The original's encoder signature for :func:`param2json`."""
    return param2json(obj)


def decodeParam(p):
    """:func:`json2param` of a dict or of its JSON text (the original's helper)."""
    return json2param(_loads(p, "param") if isinstance(p, (str, bytes)) else p)


def serializeParam(param):
    return msgs.Param(param=json.dumps(param2json(param)))


def deserializeParam(msg):
    """skiros2_msgs/Param -> Param.

    Raises:
        DeserializationError: see :func:`json2param`.
    """
    return json2param(_loads(msg.param, "param message"))


def serializeParamMap(params):
    """{key: Param} (or a ParamHandler) -> [skiros2_msgs/Param]."""
    items = params.values() if hasattr(params, "values") else params
    return [serializeParam(p) for p in items]


def deserializeParamMap(messages):
    """[skiros2_msgs/Param] -> {key: Param}.

    Raises:
        DeserializationError: see :func:`json2param`.
    """
    result = {}
    for m in messages:
        p = deserializeParam(m)
        result[p.key] = p
    return result


registerClass("skiros_wm::Element", Element, encodeElement, json2element)
registerClass("skiros_wm::Param", Param, encodeParam, json2param)
registerClass("skiros_wm::Property", Property, encodeProperty, json2property)
for _cls in (Element, Param, Property):
    types.alias(_cls.__name__, _cls)  # hand-written clients may write the bare class names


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
