"""World-model contexts and durability through a real server: the original's ``WorldModelInterface`` in a memory
context (created by its first add), every context journaled (a SIGKILL loses nothing acknowledged), damaged
journal files kept aside and what can be restored restored, an unusable journal folder refusing changes, and
ontology changes that would leave the scene with undefined terms refused.

Each test starts its own server process (the ``servers`` fixture of this folder's conftest.py) and stops it by PID.
"""

import os

import pytest


def _item(label, weight=1.0):
    from skiros2_common.core.world_element import Element

    e = Element("skiros:Product", label)
    e.setProperty("skiros:Weight", weight)
    return e


def test_the_original_client_uses_a_memory_context_created_by_its_first_add(servers):
    from skiros2_common.core.world_element import Element
    from skiros2_world_model.core.world_model_abstract_interface import WmException

    server = servers("wm_ctx").start()
    wmi = server.interface()
    cup = wmi.add_element(_item("cup", 0.3), context_id="database")  # the context does not exist before
    assert cup.id == "skiros:cup"  # ids from labels outside the scene
    twin = wmi.add_element(_item("cup"), context_id="database")
    starter = wmi.add_element(_item("starter"), context_id="database")
    assert twin.id == "skiros:cup_1" and starter.id == "skiros:starter_1"  # skiros:starter is a template individual
    got = wmi.get_element(cup.id, context_id="database")
    assert got.label == "cup" and got.getProperty("skiros:Weight").value == 0.3
    got.setProperty("skiros:Weight", 0.35)
    wmi.update_element(got, context_id="database")
    assert wmi.get_element(cup.id, context_id="database").getProperty("skiros:Weight").value == 0.35
    assert {e.id for e in wmi.resolve_elements(Element("skiros:Product"), context_id="database")} == {
        cup.id, twin.id, starter.id}
    in_scene = wmi.add_element(_item("scene cup"))
    # context "": resolve looks in every context
    everywhere = {e.id for e in wmi.resolve_elements(Element("skiros:Product"), context_id="")}
    assert {cup.id, twin.id, in_scene.id} <= everywhere
    assert not any(e.id == cup.id for e in wmi.resolve_elements(Element("skiros:Product")))  # the scene alone
    wmi.remove_element(twin, context_id="database")
    with pytest.raises(WmException, match="cup_1"):
        wmi.get_element("skiros:cup_1", context_id="database")
    # reads of a context that does not exist: nothing there, no context created
    assert wmi.resolve_elements(Element("skiros:Product"), context_id="nowhere") == []
    with pytest.raises(WmException, match="context 'nowhere'"):
        wmi.get_element(cup.id, context_id="nowhere")
    # load_and_save with any context
    assert wmi.save("database.turtle", context="database")
    assert wmi.load("memory.turtle", context="database")
    assert [e.id for e in wmi.resolve_elements(Element("skiros:Product"), context_id="database")] == ["skiros:mug"]
    assert wmi.load("database.turtle", context="shelf")  # a new context, loaded from a file
    assert {e.label for e in wmi.resolve_elements(Element("skiros:Product"), context_id="shelf")} == {
        "cup", "starter"}
    assert not wmi.save("database.owl", context="database")  # would be loaded as an ontology at every start
    assert "individuals are saved as *.turtle" in server.proc.output()


@pytest.mark.parametrize("context, why", [
    ("has space", "cannot be a context name"), ("1starts_with_digit", "cannot be a context name"),
    ("x" * 65, "cannot be a context name"), ("skiros", "holds ontology statements"),
])
def test_bad_context_names_are_refused(servers, context, why):
    from skiros2_world_model.core.world_model_abstract_interface import WmException

    server = servers("wm_badctx").start()
    wmi = server.interface()
    with pytest.raises(WmException, match=why):
        wmi.add_element(_item("x"), context_id=context)
    assert wmi.get_element("skiros:Scene-0").type == "skiros:Scene"  # the server goes on


def test_every_context_survives_a_sigkill(servers):
    from skiros2_common.core.world_element import Element

    server = servers("wm_kill").start()
    wmi = server.interface()
    cup = wmi.add_element(_item("cup", 0.3), context_id="database")
    for i in range(30):  # enough to compact the journal (snapshots) more than once
        wmi.add_element(_item(f"item{i}"), context_id="database")
    e = wmi.get_element(cup.id, context_id="database")
    e.setProperty("skiros:Weight", 0.5)
    wmi.update_element(e, context_id="database")  # acknowledged last, so in the journal only
    box = wmi.add_element(_item("scene box"))
    expected = {e.id: e.getProperty("skiros:Weight").value
                for e in wmi.resolve_elements(Element("skiros:Product"), context_id="database")}
    server.kill()
    server.start()  # as a respawn: same node name, same roscore run, same journal folder
    wmi = server.interface()
    found = {e.id: e.getProperty("skiros:Weight").value
             for e in wmi.resolve_elements(Element("skiros:Product"), context_id="database")}
    assert found == expected and found[cup.id] == 0.5
    assert wmi.get_element(box.id).label == "scene box"
    assert "Resumed the world model: restored from the snapshot" in server.proc.output()


def test_a_damaged_snapshot_is_kept_aside_and_the_server_restores_what_it_can(servers):
    from skiros2_common.core.world_element import Element

    server = servers("wm_damage").start()
    wmi = server.interface()
    labels = [wmi.add_element(_item(f"p{i}")).label for i in range(40)]  # several compactions
    server.kill()
    snapshot = next(p for p in server.journal_dir.iterdir() if p.name.endswith(".snapshot.turtle"))
    with open(snapshot, "r+b") as f:
        f.truncate(os.path.getsize(snapshot) // 2)
    server.start()
    out = server.proc.output()
    assert "WITH LOSSES" in out and "damaged snapshot" in out and "kept in" in out
    wmi = server.interface()
    assert sorted(e.label for e in wmi.resolve_elements(Element("skiros:Product"))) == sorted(labels)
    kept = list((server.journal_dir / "damaged").iterdir())
    assert len(kept) == 1 and any(p.name.endswith(".snapshot.turtle") for p in kept[0].iterdir())


def test_an_unusable_journal_folder_refuses_changes_but_the_server_serves(servers, tmp_path):
    from skiros2_world_model.core.world_model_abstract_interface import WmException

    (tmp_path / "a_file").write_text("")
    server = servers("wm_nojournal", journal_dir=tmp_path / "a_file" / "journal").start()
    wmi = server.interface()
    assert wmi.get_element("skiros:Scene-0").type == "skiros:Scene"
    for context in ("scene", "database"):
        with pytest.raises(WmException, match="would not survive a restart"):
            wmi.add_element(_item("never acknowledged"), context_id=context)
    assert "refuses every change" in server.proc.output()


def test_ontology_changes_that_would_break_the_scene_are_refused(servers):
    from skiros2_common.core.world_element import Element
    from skiros2_world_model.core.world_model_abstract_interface import WmException

    server = servers("wm_onto").start()
    wmi = server.interface()
    wmi.add_class("skiros:Gadget", "skiros:Product")
    gadget = wmi.add_element(Element("skiros:Gadget", "g"))
    in_db = wmi.add_element(Element("skiros:Gadget", "m"), context_id="database")
    both = [("skiros:Gadget", "rdfs:subClassOf", "skiros:Product"), ("skiros:Gadget", "rdf:type", "owl:Class")]
    assert not _remove_statements(wmi, both)  # together they leave elements of an undefined type: refused
    assert wmi.get_super_class("skiros:Gadget") == "skiros:Product"  # and nothing was changed
    assert _remove_statements(wmi, both[:1])  # alone, the class stays declared
    assert not _remove_statements(wmi, both[1:])  # then the declaration is the last thing that defines it
    assert not _remove_statements(wmi, [("skiros:Product", "rdfs:subClassOf", "skiros:Manipulatable")])  # a file's
    assert not _remove_statements(wmi, [("skiros:contain", "rdf:type", "owl:ObjectProperty")])
    out = server.proc.output()
    assert "undefined terms" in out and "cannot be removed at run time" in out
    assert wmi.get_element(gadget.id).type == "skiros:Gadget"
    assert wmi.get_element(in_db.id, context_id="database").type == "skiros:Gadget"
    # the scene can still be saved and loaded back
    assert wmi.save("check.turtle") and wmi.load("check.turtle")
    assert wmi.get_element(gadget.id).type == "skiros:Gadget"
    # a class nothing uses can be removed again
    wmi.add_class("skiros:Unused", "skiros:Product")
    assert _remove_statements(wmi, [("skiros:Unused", "rdfs:subClassOf", "skiros:Product"),
                                    ("skiros:Unused", "rdf:type", "owl:Class")])
    with pytest.raises(WmException):
        wmi.add_element(Element("skiros:Unused", "u"))


def _remove_statements(wmi, triples):
    from skiros2_common.ros.utils import makeStatementMsg

    return wmi._modify_ontology([makeStatementMsg(s, p, o, False) for s, p, o in triples])


def test_a_sigkill_while_the_journal_compacts_loses_nothing_acknowledged(servers):
    """Adds as fast as a client can while snapshots are written over and over (every ~2x the scene's size in
    records), then a SIGKILL at whatever point the journal is: every acknowledged element is there after the
    respawn."""
    import threading

    from skiros2_common.core.world_element import Element
    from skiros2_common.testing import wait_for
    from skiros2_world_model.core.world_model_abstract_interface import WmException

    server = servers("wm_compacting", extra=["_journal_compact_every:=3"]).start()
    wmi = server.interface()
    acknowledged, stop = [], threading.Event()

    def writer():
        i = 0
        while not stop.is_set():
            try:
                acknowledged.append(wmi.add_element(_item(f"k{i}")).id)
            except WmException:
                return  # the server is gone: that request was not acknowledged
            i += 1

    thread = threading.Thread(target=writer, daemon=True)
    thread.start()
    assert wait_for(lambda: len(acknowledged) >= 80, 60.0), len(acknowledged)
    server.kill()
    stop.set()
    thread.join(60.0)
    server.start()
    found = {e.id for e in server.interface().resolve_elements(Element("skiros:Product"))}
    assert set(acknowledged) <= found, sorted(set(acknowledged) - found)
