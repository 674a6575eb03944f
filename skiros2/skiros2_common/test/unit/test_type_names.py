"""Type names in messages are looked up in the registry only: no name a client sends imports or runs anything.

The class under test: every type name a message can carry (Property ``dataType``, Param ``type``, the ``type`` of a
property inside Element or Param JSON) through every decoding entry point. Its members: a module with a side effect
on import (written into a temporary folder on ``sys.path``), a package whose ``__main__`` is a command-line entry
point, dotted paths to functions and classes, builtins such as ``os.system`` or ``eval``, names with odd characters
and values that are no names at all. Each is refused with a DeserializationError that names it and says how to
register a type; nothing is imported; the registered types still round-trip.
"""

import json
import logging
import os
import subprocess
import sys
import textwrap

import pytest

import skiros2_common.ros.utils as utils
import skiros2_msgs.msg as msgs
from skiros2_common.core.params import Param, ParamTypes
from skiros2_common.core.property import Property
from skiros2_common.core.type_registry import DeserializationError, types
from skiros2_common.core.world_element import Element
from skiros2_common.tools.logger import LOGGER_NAME

PROBE_MODULES = ("skiros2_probe_side_effect", "skiros2_probe_cli", "skiros2_probe_cli.__main__", "skiros2_probe_tool")


@pytest.fixture
def probes(tmp_path, monkeypatch):
    """Importable modules whose top-level code writes a marker file; the folder is first on sys.path."""
    folder = tmp_path / "importable"
    markers = tmp_path / "markers"
    folder.mkdir()
    markers.mkdir()

    def write(relative, body):
        path = folder / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(body))

    mark = f"import pathlib\npathlib.Path({str(markers)!r}, __name__).write_text('imported')\n"
    write("skiros2_probe_side_effect.py", mark + "class Probe:\n    pass\n\n\ndef main():\n    pass\n")
    write("skiros2_probe_cli/__init__.py", "")
    write("skiros2_probe_cli/__main__.py", mark + "def main():\n    pass\n\n\nmain()\n")
    write("skiros2_probe_tool.py", mark + "def main():\n    pass\n\n\nif __name__ == '__main__':\n    main()\n")
    # the control: imported in a fresh interpreter, each probe leaves its marker (so a test below would see one)
    env = dict(os.environ, PYTHONPATH=f"{folder}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    subprocess.run([sys.executable, "-c", "import skiros2_probe_side_effect, skiros2_probe_cli.__main__, "
                                          "skiros2_probe_tool"], env=env, check=True, timeout=60)
    assert sorted(p.name for p in markers.iterdir()) == sorted(PROBE_MODULES[:1] + PROBE_MODULES[2:])
    for p in markers.iterdir():
        p.unlink()
    monkeypatch.syspath_prepend(str(folder))
    yield markers
    for name in PROBE_MODULES:
        sys.modules.pop(name, None)


HOSTILE_NAMES = [
    # modules with a side effect on import, and what they define
    "skiros2_probe_side_effect", "skiros2_probe_side_effect.Probe", "skiros2_probe_side_effect.main",
    # command-line entry points
    "skiros2_probe_cli", "skiros2_probe_cli.__main__", "skiros2_probe_cli.__main__.main", "skiros2_probe_tool.main",
    "json.tool.main", "pydoc.cli", "this",
    # dotted paths to functions and classes, builtins
    "os.system", "os", "os.path.join", "subprocess.Popen", "shutil.rmtree", "builtins.eval", "builtins.str",
    "eval", "exec", "__import__", "open", "print", "type", "object", "compile", "breakpoint",
    "collections.OrderedDict", "skiros2_common.core.world_element.Element",
    # odd characters
    "", " ", "str ", " str", "STR", "Str", "str\n", "str\x00", "\x00", "../str", "str;float", "skiros_wm::element",
    "skiros_wm::Element;os.system", "float()", "float.__class__", "__class__", "str\x1b[31m", "\u202estr",
    "s\u0074r\u200b", "\U0001f600", "x" * 10_000,
]
NOT_NAMES = [5, None, ["str"], {"str": 1}, True, 1.5]


def _param_text(name, values=()):
    return json.dumps({"key": "K", "description": "", "specType": 0, "type": name, "values": list(values)})


def _element_json(name):
    return {"id": "", "label": "", "type": "skiros:Box", "properties": {"k": {"key": "k", "type": name, "values": []}},
            "relations": []}


ENTRY_POINTS = {
    "str2type": lambda name: utils.str2type(name),
    "getTypeFromStr": lambda name: utils.getTypeFromStr(name),
    "decode": lambda name: utils.decode([1], name),
    "Param message": lambda name: utils.deserializeParam(msgs.Param(param=_param_text(name))),
    "Param message with values": lambda name: utils.deserializeParamMap([msgs.Param(param=_param_text(name, [1]))]),
    "Param JSON": lambda name: utils.decodeParam(json.loads(_param_text(name))),
    "property JSON": lambda name: utils.json2property({"key": "k", "type": name, "values": ["x"]}),
    "Property message": lambda name: utils.deserializePropertyMap([msgs.Property(key="k", dataValue="[]",
                                                                                 dataType=name)]),
    "WmElement message": lambda name: utils.msg2element(msgs.WmElement(
        id="skiros:Box-1", type="skiros:Box", properties=[msgs.Property(key="k", dataValue="[1]", dataType=name)])),
    "Element JSON": lambda name: utils.json2element(_element_json(name)),
    "Element JSON in a Param": lambda name: utils.deserializeParam(msgs.Param(param=_param_text(
        "skiros_wm::Element", [_element_json(name)]))),
}


def test_unregistered_type_names_are_refused_and_nothing_is_imported(probes):
    modules_before = set(sys.modules)
    known_before = types.known_names()
    for name in HOSTILE_NAMES + NOT_NAMES:
        for where, decode in ENTRY_POINTS.items():
            with pytest.raises(DeserializationError) as info:
                decode(name)
            text = str(info.value)
            assert isinstance(info.value, ValueError)
            if isinstance(name, str):
                assert "unknown type name" in text and "never imported" in text, (where, name, text)
                assert "registerClass(name, cls, encoder, decoder)" in text, (where, name)
                assert repr(name)[:40] in text, (where, name, text)
            else:   # (a message field given None holds its default, "")
                assert "a type name must be a string" in text or "unknown type name ''" in text, (where, name, text)
            assert len(text) < 2000, (where, len(text))              # a long name is cut, not echoed
            assert "\n" not in text and "\x00" not in text and "\x1b" not in text   # escaped for log lines
    assert list(probes.iterdir()) == [], "a probe module was imported"
    assert not (set(sys.modules) - modules_before), "decoding imported a module"
    assert types.known_names() == known_before                      # unknown names are not remembered


def test_the_error_says_which_names_are_known(probes):
    with pytest.raises(DeserializationError) as info:
        utils.str2type("skiros2_probe_side_effect.Probe")
    text = str(info.value)
    for known in ("str", "float", "int", "bool", "dict", "list", "skiros_wm::Element", "skiros_wm::Param"):
        assert known in text


class Pose:
    def __init__(self, x, y):
        self.x, self.y = x, y


class Label(str):
    """A str subclass registered the original's other way: registerCtype (its wire name) and registerDecoder."""


class Broken:
    """Registered with a decoder that returns something else."""


utils.registerClass("test_type_names::Pose", Pose, lambda _enc, p: {"x": p.x, "y": p.y},
                    lambda d: Pose(d["x"], d["y"]))
utils.registerCtype("test_type_names::Label", Label)
utils.registerDecoder("test_type_names::Label", Label)
utils.registerClass("test_type_names::Broken", Broken, None, lambda d: 5)

REGISTERED = [  # (type name on the wire, values, the type it decodes to, the name it is sent back as)
    ("str", ["a", "b"], str, "str"), ("float", [1.5, 2], float, "float"), ("int", [3], int, "int"),
    ("bool", [True, False], bool, "bool"), ("dict", [{"a": [1]}], dict, "dict"), ("list", [[1, "x"]], list, "list"),
    ("tuple", [[1, 2]], tuple, "tuple"), ("NoneType", [], type(None), "NoneType"),
    ("unicode", ["a"], str, "str"), ("long", [7], int, "int"),                # what Python 2 clients send
    ("skiros_wm::Element", [{"id": "skiros:Box-1", "label": "b", "type": "skiros:Box"}], Element,
     "skiros_wm::Element"),
    ("Element", [{"type": "skiros:Box"}], Element, "skiros_wm::Element"),   # the bare class name decodes too
    ("skiros_wm::Property", [{"key": "k", "type": "int", "values": [1]}], Property, "skiros_wm::Property"),
    ("skiros_wm::Param", [json.loads(_param_text("float", [1.0]))], Param, "skiros_wm::Param"),
    ("test_type_names::Pose", [{"x": 1, "y": 2}], Pose, "test_type_names::Pose"),
    ("test_type_names::Label", ["tag"], Label, "test_type_names::Label"),
]


@pytest.mark.parametrize("name,values,cls,sent_as", REGISTERED)
def test_registered_type_names_round_trip(name, values, cls, sent_as):
    param = utils.deserializeParam(msgs.Param(param=_param_text(name, values)))
    assert param.dataType() is cls and len(param.values) == len(values)
    assert all(isinstance(v, cls) for v in param.values)
    again = json.loads(utils.serializeParam(param).param)
    assert again["type"] == sent_as
    twice = utils.deserializeParam(utils.serializeParam(param))
    assert twice.dataType() is param.dataType() and utils.param2json(twice) == utils.param2json(param)
    props = utils.deserializePropertyMap(utils.serializePropertyMap([Property("k", param.dataType())]))
    assert props["k"].dataType() is param.dataType() and props["k"].values == []


def test_registration_keeps_the_first_binding(caplog):
    caplog.set_level(logging.WARNING, logger=LOGGER_NAME)

    class Other:
        pass

    utils.registerClass("test_type_names::Pose", Other)                 # the name stands for Pose already
    assert utils.str2type("test_type_names::Pose") is Pose
    utils.registerCtype("std::string", str)                             # a builtin keeps its wire name ...
    assert utils.type2str(str) == "str" and utils.str2type("std::string") is str   # ... the name decodes to it
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert any("test_type_names::Pose" in w for w in warnings) and any("std::string" in w for w in warnings)
    with pytest.raises(TypeError):
        utils.registerClass("", Pose)
    with pytest.raises(TypeError):
        utils.registerCtype("test_type_names::NotAClass", "str")


def test_a_subclass_is_sent_under_its_registered_base():
    import collections

    class Cup(Element):
        pass

    assert utils.type2str(collections.OrderedDict) == "dict"
    back = utils.deserializeParam(utils.serializeParam(Param("C", "", Cup("skiros:Cup"), ParamTypes.Required)))
    assert back.dataType() is Element and back.value.type == "skiros:Cup"


def test_a_registered_decoder_that_fails_is_a_deserialization_error():
    with pytest.raises(DeserializationError, match="test_type_names::Pose value does not decode"):
        utils.deserializeParam(msgs.Param(param=_param_text("test_type_names::Pose", [{"x": 1}])))
    with pytest.raises(DeserializationError, match="test_type_names::Pose value does not decode"):
        utils.deserializeParam(msgs.Param(param=_param_text("test_type_names::Pose", ["not an object"])))
    with pytest.raises(DeserializationError, match="is not a test_type_names::Broken"):
        utils.deserializeParam(msgs.Param(param=_param_text("test_type_names::Broken", [{}])))
