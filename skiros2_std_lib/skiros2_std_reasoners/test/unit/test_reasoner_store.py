"""Unit tests of AauSpatialReasoner hosted by the real scene store (skiros2_world_model.core), tf faked."""

import math

import pytest

from skiros2_common.core.world_element import Element
from skiros2_common.testing import wait_for
from skiros2_std_reasoners import spatial_relations as sr


def product(label, position=(0.0, 0.0, 0.0), parent=None, size=None, **props):
    e = Element("skiros:Product", label)
    e.setData(":Position", list(position))
    if size is not None:
        e.setData(":Size", list(size))
    if parent is not None:
        e.addRelation(parent, "skiros:contain", "-1")
    for key, value in props.items():
        e.setProperty(f"skiros:{key}", value)
    return e


def prop(e, key):
    return e.getProperty(f"skiros:{key}").value


def test_scene_root_gets_the_default_frame(store):
    assert prop(store.get_element("skiros:Scene-0"), "FrameId") == "map"


def test_add_completes_frames_parent_and_publishes(store, reasoner, fake_tf):
    e = store.add_element(product("box", (1, 2, 3)), "test")
    assert prop(e, "FrameId") == e.id
    assert prop(e, "BaseFrameId") == "map"
    assert e.getData(":Orientation") == [0.0, 0.0, 0.0, 1.0]
    assert e.hasRelation("skiros:Scene-0", "skiros:contain", "-1")
    reasoner.cycle()
    assert len(fake_tf.sent) == 1
    assert fake_tf.last() == {e.id: ("map", (1.0, 2.0, 3.0), (0.0, 0.0, 0.0, 1.0))}


def test_all_frames_go_in_one_prebuilt_message(store, reasoner, fake_tf):
    ids = [e.id for e in store.add_elements([product(f"p{i}", (i, 0, 0)) for i in range(300)], "test")]
    reasoner.cycle()
    reasoner.cycle()
    assert len(fake_tf.sent) == 2
    assert [c for _p, c, *_ in fake_tf.sent[-1]] == ids
    stamps = {s for _p, _c, s, *_ in fake_tf.sent[-1]}
    assert len(stamps) == 1 and stamps != {s for _p, _c, s, *_ in fake_tf.sent[0]}
    batch = list(reasoner._frames.batch)
    reasoner.cycle()
    assert all(a is b for a, b in zip(batch, reasoner._frames.batch, strict=True))  # no message built per cycle
    moved = store.get_element(ids[5])
    moved.setData(":Position", [50.0, 1.0, 0.0])
    store.update_element(moved, "test")
    assert reasoner._frames.batch[5] is batch[5]
    reasoner.cycle()
    assert fake_tf.last()[ids[5]][1] == (50.0, 1.0, 0.0)


def test_equal_stamps_are_not_republished(store, reasoner, fake_tf):
    store.add_element(product("box"), "test")
    reasoner.cycle()
    fake_tf.step = 0.0                    # time stands still (paused simulation)
    reasoner.cycle()
    assert len(fake_tf.sent) == 1
    fake_tf.step = 0.04
    reasoner.cycle()
    assert len(fake_tf.sent) == 2


def test_publish_tf_false_and_removal(store, reasoner, fake_tf):
    a = store.add_element(product("a"), "test")
    b = store.add_element(product("b", PublishTf=False), "test")
    reasoner.cycle()
    assert set(fake_tf.last()) == {a.id}
    assert not b.hasRelation("skiros:Scene-0", "skiros:contain", "-1")  # only published elements get a parent
    b.setProperty("skiros:PublishTf", True)
    store.update_element(b, "test")
    reasoner.cycle()
    assert set(fake_tf.last()) == {a.id, b.id}
    store.remove_element(a.id, "test")
    reasoner.cycle()
    assert set(fake_tf.last()) == {b.id}


def test_children_use_the_nearest_published_ancestor(store, reasoner, fake_tf):
    table = store.add_element(product("table", (2, 0, 0)), "test")
    loc = Element("skiros:Location", "shelf")          # no pose, no reasoner: skipped
    loc.addRelation(table.id, "skiros:contain", "-1")
    loc = store.add_element(loc, "test")
    cup = store.add_element(product("cup", (0.1, 0, 0.5), loc.id), "test")
    assert prop(cup, "BaseFrameId") == table.id
    hidden = store.add_element(product("hidden", (0, 0, 0), table.id, PublishTf=False), "test")
    inner = store.add_element(product("inner", (0, 0, 1), hidden.id), "test")
    assert prop(inner, "BaseFrameId") == table.id
    reasoner.cycle()
    assert fake_tf.last()[cup.id][0] == table.id


def test_moving_an_element_to_another_parent_rebases_its_pose(store, reasoner, fake_tf):
    a = product("a", (1, 0, 0))
    a.setData(":OrientationEuler", [0, 0, math.pi / 2])
    a = store.add_element(a, "test")
    b = store.add_element(product("b", (0, 5, 0)), "test")
    cup = store.add_element(product("cup", (1, 0, 0), a.id), "test")   # at (1, 1, 0) in map
    cup.removeRelation({"src": a.id, "type": "skiros:contain", "dst": "-1"})
    cup.addRelation(b.id, "skiros:contain", "-1")
    cup = store.update_element(cup, "test")
    assert prop(cup, "BaseFrameId") == b.id
    assert cup.getData(":Position") == pytest.approx([1.0, -4.0, 0.0])
    assert sr.q_angle(cup.getData(":Orientation")) == pytest.approx(math.pi / 2)
    x, y, z, w = cup.getData(":Orientation")
    assert (x, y) == pytest.approx((0, 0)) and z * w > 0


def test_rebase_through_tf_waits_for_the_transform(store, reasoner, fake_tf):
    e = store.add_element(product("ext", (1, 0, 0), BaseFrameId="world"), "test")
    assert prop(e, "BaseFrameId") == "world"                # no tf yet: queued
    reasoner.cycle()
    assert fake_tf.last()[e.id][0] == "world"
    fake_tf.frames[("map", "world")] = ((0.0, 0.0, 2.0), sr.IDENTITY_Q)
    store.changes.clear()
    reasoner.cycle()
    stored = store.get_element(e.id)
    assert prop(stored, "BaseFrameId") == "map"
    assert stored.getData(":Position") == pytest.approx([1.0, 0.0, 2.0])
    assert ("update", [e.id], None, "AauSpatialReasoner") in store.changes
    reasoner.cycle()
    assert fake_tf.last()[e.id] == ("map", (1.0, 0.0, 2.0), (0.0, 0.0, 0.0, 1.0))


def test_linked_elements_follow_tf_and_are_written_back(store, reasoner, fake_tf):
    grip = store.add_element(product("gripper", LinkedToFrameId="tool0"), "test")
    child = store.add_element(product("held", (0, 0, 0.1), grip.id), "test")
    assert prop(child, "BaseFrameId") == "tool0"           # a linked ancestor lends its tf frame
    reasoner.cycle()                                        # no tf yet: nothing written
    assert not [c for c in store.changes if c[0] == "update"]
    q = sr.quaternion_from_euler(0, 0, 0.5)
    fake_tf.frames[("map", "tool0")] = ((0.5, 0.2, 1.0), q)
    reasoner.cycle()
    stored = store.get_element(grip.id)
    assert stored.getData(":Position") == pytest.approx([0.5, 0.2, 1.0])
    assert stored.getData(":Orientation") == pytest.approx(list(q))
    assert prop(stored, "TfTimeStamp") > 0
    updates = [c for c in store.changes if c[0] == "update"]
    assert updates == [("update", [grip.id], None, "AauSpatialReasoner")]
    reasoner.cycle()
    assert fake_tf.last()[grip.id][1] == pytest.approx((0.5, 0.2, 1.0))
    # below the thresholds: no write
    fake_tf.frames[("map", "tool0")] = ((0.5 + 5e-7, 0.2, 1.0), q)
    reasoner.cycle()
    assert len([c for c in store.changes if c[0] == "update"]) == 1
    fake_tf.frames[("map", "tool0")] = ((0.6, 0.2, 1.0), q)
    reasoner.cycle()
    assert store.get_element(grip.id).getData(":Position") == pytest.approx([0.6, 0.2, 1.0])


def test_velocity_is_integrated(store, reasoner, fake_tf):
    e = store.add_element(product("cart", (1, 0, 0), VelocityX=0.5, VelocityZ=-1.0), "test")
    reasoner.cycle(dt=0.2)
    stored = store.get_element(e.id)
    assert stored.getData(":Position") == pytest.approx([1.1, 0.0, -0.2])
    assert fake_tf.last()[e.id][1] == pytest.approx((1.1, 0.0, -0.2))
    stored.setProperty("skiros:VelocityX", 0.0)
    stored.setProperty("skiros:VelocityZ", 0.0)
    store.update_element(stored, "test")
    reasoner.cycle(dt=0.2)
    assert store.get_element(e.id).getData(":Position") == pytest.approx([1.1, 0.0, -0.2])


def test_push_to_frame_id_publishes_an_alias(store, reasoner, fake_tf):
    e = store.add_element(product("box", (1, 0, 0), PushToFrameId="box_alias"), "test")
    reasoner.cycle()
    last = fake_tf.last()
    assert last[e.id] == last["box_alias"]


def test_partial_property_update_keeps_tracking(store, reasoner, fake_tf):
    e = store.add_element(product("box", (1, 0, 0)), "test")
    partial = Element(e.type, e.label, e.id)
    for key in reasoner.getAssociatedProperties():
        if e.hasProperty(key):
            partial._properties[key] = e.getProperty(key)
    partial.setData(":Position", [3.0, 0.0, 0.0])
    store.update_properties(partial, "test", "AauSpatialReasoner")
    stored = store.get_element(e.id)
    assert stored.hasProperty("skiros:DiscreteReasoner", "AauSpatialReasoner")
    assert stored.hasRelation("skiros:Scene-0", "skiros:contain", "-1")
    reasoner.cycle()
    assert fake_tf.last()[e.id][1] == (3.0, 0.0, 0.0)


def test_detaching_the_reasoner_untracks(store, reasoner, fake_tf):
    e = store.add_element(product("box"), "test")
    e.unsetReasoner("AauSpatialReasoner")
    store.update_element(e, "test")
    reasoner.cycle()
    assert fake_tf.sent == []


def test_reset_and_load_resync(store, reasoner, fake_tf, tmp_path):
    a = store.add_element(product("a", (1, 0, 0)), "test")
    b = store.add_element(product("b", (0, 1, 0), a.id), "test")
    path = tmp_path / "scene.turtle"
    store.save(path)
    store.reset()
    reasoner.cycle()
    assert fake_tf.sent == []
    store.load(path)
    reasoner.cycle()
    assert fake_tf.last() == {a.id: ("map", (1.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)),
                              b.id: (a.id, (0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0))}


def test_run_thread_publishes_until_stopped(store, reasoner, fake_tf):
    """The loop publishes again and again while it runs and not after stop (its rate: bench/bench_tf.py)."""
    store.add_element(product("box"), "test")
    reasoner.execute()
    thread = reasoner._thread
    assert wait_for(lambda: len(fake_tf.sent) >= 3, 10.0)
    reasoner.stop(timeout=10.0)
    assert not thread.is_alive()  # the loop has ended: nothing is sent any more
    n = len(fake_tf.sent)
    reasoner.cycle()  # a cycle by hand still works after the loop was stopped
    assert len(fake_tf.sent) == n + 1


def test_compute_relations(store, reasoner, fake_tf):
    table = store.add_element(product("table", (2, 0, 0.5), size=(1, 1, 0.1)), "test")
    cup = store.add_element(product("cup", (0.2, 0, 0.15), table.id, size=(0.2, 0.2, 0.2)), "test")
    far = store.add_element(product("far", (5, -3, 0.65), size=(0.2, 0.2, 0.2)), "test")
    assert reasoner.computeRelations(table, cup) == [":diX", ":diY", ":mZ", ":eqA"]
    assert reasoner.computeRelations(cup, table) == [":dX", ":dY", ":miZ", ":eqA"]
    # different base frames: through the reasoner's own frames
    assert reasoner.computeRelations(table, far) == [":pX", ":piY", ":mZ", ":eqA"]
    assert reasoner.computeRelations(cup, far)[:2] == [":pX", ":piY"]
    metrics = reasoner.computeRelations(table, far, with_metrics=True)
    assert metrics[0][0] == ":pX" and metrics[0][1] == pytest.approx(2.4)
    nothing = Element("skiros:Product", "abstract")
    assert reasoner.computeRelations(table, nothing) == [":unknownT"]
    stranger = product("stranger", BaseFrameId="elsewhere")
    assert reasoner.computeRelations(table, stranger) == [":unknownT"]
    fake_tf.frames[("map", "elsewhere")] = ((2.0, 0.0, 0.5), sr.IDENTITY_Q)
    assert reasoner.computeRelations(table, stranger) == [":diX", ":diY", ":diZ", ":eqA"]  # a point inside


def test_get_transform_and_transform(store, reasoner, fake_tf):
    a = store.add_element(product("a", (1, 2, 0)), "test")
    b = store.add_element(product("b", (0, 0, 1), a.id), "test")
    assert reasoner.get_transform("map", b.id) == ((1.0, 2.0, 1.0), (0.0, 0.0, 0.0, 1.0))
    assert reasoner.get_transform(b.id, "map")[0] == pytest.approx((-1.0, -2.0, -1.0))
    assert reasoner.get_transform("map", "nowhere") == (None, None)
    e = store.get_element(b.id)
    assert reasoner.transform(e, "map")
    assert prop(e, "BaseFrameId") == "map" and e.getData(":Position") == [1.0, 2.0, 1.0]
    assert not reasoner.transform(e, "nowhere")


def test_changes_of_a_cycle_are_written_in_one_update(store, reasoner, fake_tf, monkeypatch):
    a = store.add_element(product("a", LinkedToFrameId="frame_a"), "test")
    b = store.add_element(product("b", LinkedToFrameId="frame_b"), "test")
    fake_tf.frames[("map", "frame_a")] = ((1.0, 0.0, 0.0), sr.IDENTITY_Q)
    fake_tf.frames[("map", "frame_b")] = ((2.0, 0.0, 0.0), sr.IDENTITY_Q)
    store.changes.clear()
    reasoner.cycle()
    assert store.changes == [("update", [a.id, b.id], None, "AauSpatialReasoner")]

    batch = store.update_properties_many

    def refuse(elements, *args, **kwargs):
        elements = list(elements)
        if len(elements) > 1:
            raise RuntimeError("all or none")
        return batch(elements, *args, **kwargs)

    monkeypatch.setattr(store, "update_properties_many", refuse)
    fake_tf.frames[("map", "frame_a")] = ((1.5, 0.0, 0.0), sr.IDENTITY_Q)
    fake_tf.frames[("map", "frame_b")] = ((2.5, 0.0, 0.0), sr.IDENTITY_Q)
    store.changes.clear()
    reasoner.cycle()                                    # the batch fails: element by element
    assert store.changes == [("update", [a.id], None, "AauSpatialReasoner"),
                             ("update", [b.id], None, "AauSpatialReasoner")]
    assert store.get_element(b.id).getData(":Position")[0] == 2.5


def test_short_predicate_names_are_recognised(store, reasoner):
    table = store.add_element(product("table", (1, 0, 0)), "test")
    cup = Element("skiros:Product", "cup")
    cup.setData(":Position", [0.0, 0.0, 0.1])
    cup.addRelation(table.id, ":contain", "-1")
    cup = store.add_element(cup, "test")
    assert prop(cup, "BaseFrameId") == table.id
    assert not cup.hasRelation("skiros:Scene-0", "skiros:contain", "-1")
