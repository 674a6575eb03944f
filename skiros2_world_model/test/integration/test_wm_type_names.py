"""A real world model server refuses type names it does not know, and imports nothing because of them.

A module with a side effect on import (it writes a marker file) is put on the server's Python path; clients then
name it, and a class in it, as the ``dataType`` of a Property in every kind of request that carries elements. The
server answers each with a clean error naming the type, the marker never appears, and the server keeps serving.
"""

import os
import subprocess
import textwrap

import pytest

PROBE = "skiros2_wm_type_probe"


@pytest.fixture
def probe(tmp_path):
    """(folder holding the probe module, marker file its import writes)."""
    folder = tmp_path / "importable"
    folder.mkdir()
    marker = tmp_path / "imported.marker"
    (folder / f"{PROBE}.py").write_text(textwrap.dedent(f"""\
        import pathlib
        pathlib.Path({str(marker)!r}).write_text("the server imported me")


        class Probe:
            pass
        """))
    return folder, marker


@pytest.fixture
def server_env(ros_node, probe):
    folder, marker = probe
    env = dict(ros_node.env)
    env["PYTHONPATH"] = f"{folder}{os.pathsep}{env.get('PYTHONPATH', '')}"
    # the control: with this environment an import of the probe does leave the marker
    subprocess.run(["python3", "-c", f"import {PROBE}"], env=env, check=True, timeout=60)
    assert marker.exists()
    marker.unlink()
    return env


def _element_msg(data_type, eid="", etype="skiros:Product", label="probe"):
    import skiros2_msgs.msg as msgs

    return msgs.WmElement(id=eid, type=etype, label=label, properties=[
        msgs.Property(key="skiros:Weight", dataValue="[]", dataType=data_type)])


def test_type_names_from_clients_are_refused_without_import(server_env, probe, start_node, tmp_path):
    import rospy

    import skiros2_msgs.msg as msgs
    import skiros2_msgs.srv as srvs
    from skiros2_common.core.world_element import Element
    from skiros2_common.ros.utils import element2msg, msg2element

    _, marker = probe
    workspace, journal = tmp_path / "ws", tmp_path / "journal"
    workspace.mkdir()
    server = start_node(["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm_types",
                         f"_workspace_dir:={workspace}", f"_journal_dir:={journal}"], "wm_types", env=server_env)
    server.wait_for_services(["/wm_types/get"], timeout=60.0)
    modify = rospy.ServiceProxy("/wm_types/modify", srvs.WmModify)
    get = rospy.ServiceProxy("/wm_types/get", srvs.WmGet)

    requests = {
        "add": lambda name: modify(author="test", action="add", context="scene", elements=[_element_msg(name)]),
        "update_properties": lambda name: modify(author="test", action="update_properties", context="scene",
                                                 elements=[_element_msg(name, "skiros:Scene-0", "skiros:Scene")]),
        "update": lambda name: modify(author="test", action="update", context="scene",
                                      elements=[_element_msg(name, "skiros:Scene-0", "skiros:Scene")]),
        "resolve": lambda name: get(action="resolve", context="scene", element=_element_msg(name)),
    }
    for name in (PROBE, f"{PROBE}.Probe", "os.system", "subprocess.Popen"):
        for action, call in requests.items():
            with pytest.raises(rospy.ServiceException) as info:
                call(name)
            text = str(info.value)
            assert f"unknown type name '{name}'" in text and "never imported" in text, (action, text)
            assert not marker.exists(), f"the server imported {PROBE} on {action} with dataType {name}"
    assert server.alive()
    # still serving: a well-formed element is added and read back
    good = Element("skiros:Product", "after the probes")
    good.setProperty("skiros:Weight", 1.0)
    good.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    added = msg2element(modify(author="test", action="add", context="scene", elements=[element2msg(good)]).elements[0])
    back = msg2element(get(action="get", context="scene", element=msgs.WmElement(id=added.id)).elements[0])
    assert back.label == "after the probes" and back.getProperty("skiros:Weight").value == 1.0
    assert not marker.exists()
    out = server.output()
    assert "Traceback" not in out and f"unknown type name '{PROBE}.Probe'" in out
