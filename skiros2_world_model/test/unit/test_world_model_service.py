"""The world model service without ROS (core/world_model_service.py): the handlers the node advertises, called
directly with request messages."""

import os

import pytest

import skiros2_msgs.msg as msgs
import skiros2_msgs.srv as srvs
from skiros2_common.core.world_element import Element
from skiros2_common.ros.utils import element2msg
from skiros2_world_model.core.local_world_model_interface import base_ontology_dir
from skiros2_world_model.core.world_model import WorldModelError
from skiros2_world_model.core.world_model_service import ShuttingDown, WorldModelConfig, WorldModelService


def product(label, in_scene=True):
    e = Element("skiros:Product", label)
    if in_scene:
        e.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    return e


@pytest.fixture
def service(tmp_path):
    workspace = tmp_path / "ws"
    workspace.mkdir()
    stopping = {"now": False}
    published = []
    s = WorldModelService(WorldModelConfig(workspace_dir=str(workspace), base_dir=base_ontology_dir(),
                                           journal_dir=str(tmp_path / "journal")),
                          publish=published.append, stop_requested=lambda: stopping["now"])
    s.start()
    s.stopping, s.published, s.workspace = stopping, published, workspace
    yield s
    s.shutdown("test end")


def add(service, label, context="scene"):
    return service.modify(srvs.WmModifyRequest(author="t", action="add", context=context, elements=[
        element2msg(product(label, context == "scene"))])).elements[0]


def test_every_change_is_refused_once_shutdown_begins(service):
    kept = add(service, "before")
    service.stopping["now"] = True  # the process began to shut down (rospy's pre-shutdown)
    attempts = {  # each kind of change
        "modify": lambda: service.modify(srvs.WmModifyRequest(author="t", action="add", context="scene",
                                                              elements=[element2msg(product("after"))])),
        "modify a context": lambda: service.modify(srvs.WmModifyRequest(
            author="t", action="add", context="database", elements=[element2msg(product("after"))])),
        "remove": lambda: service.modify(srvs.WmModifyRequest(author="t", action="remove", context="scene",
                                                              elements=[msgs.WmElement(id=kept.id)])),
    }
    for attempt in attempts.values():
        with pytest.raises(ShuttingDown, match="shutting down"):
            attempt()
    relation = msgs.Relation(subjectId="skiros:Scene-0", predicate="skiros:hasA", objectId=kept.id)
    assert not service.set_relation(srvs.WmSetRelationRequest(author="t", relation=relation, value=True)).ok
    assert not service.load_and_save(srvs.WoLoadAndSaveRequest(action="load", filename="x.turtle", context="")).ok
    assert not service.ontology_modify(srvs.WoModifyRequest(author="t", context="", statements=[msgs.Statement(
        relation=msgs.Relation("skiros:X", "rdf:type", "owl:Class"), value=True)])).ok
    # reads still work, and nothing changed
    got = service.get(srvs.WmGetRequest(action="resolve", context="",
                                        element=element2msg(Element("skiros:Product"))))
    assert [m.id for m in got.elements] == [kept.id]


@pytest.mark.parametrize("name", ["outside.turtle", "sub/outside.turtle"])
def test_a_symlink_in_the_workspace_pointing_outside_is_refused(service, tmp_path, name):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.turtle").write_text("# not for the world model\n")
    link = service.workspace / name
    link.parent.mkdir(parents=True, exist_ok=True)
    os.symlink(outside / "secret.turtle", link)
    os.symlink(outside, service.workspace / f"dir-{link.parent.name}")
    for action, filename in (("load", name), ("save", name), ("save", f"dir-{link.parent.name}/new.turtle"),
                             ("load", f"dir-{link.parent.name}/secret.turtle")):
        assert not service.load_and_save(srvs.WoLoadAndSaveRequest(action=action, filename=filename,
                                                                   context="scene")).ok, (action, filename)
    assert (outside / "secret.turtle").read_text() == "# not for the world model\n"
    assert not (outside / "new.turtle").exists()


def test_monitor_messages_form_a_snapshot_chain(service):
    service.published.clear()
    a = add(service, "a")
    ids = [(m.prev_snapshot_id, m.snapshot_id, m.action) for m in service.published]
    assert [action for *_, action in ids] == ["add", "add"]  # the relation, then the element
    assert ids[1][0] == ids[0][1] and service.snapshot_id == ids[1][1]
    add(service, "in memory", context="database")  # other contexts do not publish
    assert len(service.published) == 2 and a.id


def test_refusals_are_world_model_errors_naming_what_was_wrong(service):
    with pytest.raises(WorldModelError, match="unknown element id 'skiros:Product-4242'"):
        service.get(srvs.WmGetRequest(action="get", context="scene", element=msgs.WmElement(id="skiros:Product-4242")))
    with pytest.raises(WorldModelError, match="unknown action 'fetch'"):
        service.get(srvs.WmGetRequest(action="fetch", context="scene", element=msgs.WmElement(id="skiros:Scene-0")))
