"""The scene model follows the monitor's snapshot chain, asks for a resync on a gap, and applies what arrived while
the scene was being read on top of it; the tree places each element under one parent."""

from skiros2_common.core.world_element import Element
from skiros2_gui.core.scene import APPLIED, IGNORED, RESYNC, MonitorEvent, SceneModel, TreePredicates, scene_tree


def element(eid, label="", parent=None, pred="skiros:contain"):
    e = Element(eid.rsplit("-", 1)[0], label, eid)
    if parent:
        e.addRelation(parent, pred, "-1")
    return e


def event(prev, snap, action="update", elements=(), relations=()):
    return MonitorEvent(prev, snap, action, list(elements), list(relations))


def test_changes_apply_while_the_chain_holds_and_a_gap_asks_for_a_resync():
    model = SceneModel()
    model.reset([element("skiros:Scene-0")], "s0")
    assert model.apply(event("s0", "s1", "add", [element("skiros:Product-1", "cup", "skiros:Scene-0")])) == APPLIED
    assert model.get("skiros:Product-1").label == "cup"
    assert model.apply(event("s1", "s1")) == IGNORED                     # already applied
    assert model.apply(event("sX", "s2", "add", [element("skiros:Product-2")])) == RESYNC
    assert model.apply(event("s1", "s2", "reset")) == RESYNC
    assert model.apply(event("s1", "s2", "remove", [element("skiros:Product-1")])) == APPLIED
    assert model.get("skiros:Product-1") is None


def test_relation_messages_change_both_ends_without_touching_shared_objects():
    model = SceneModel()
    cup = element("skiros:Product-1", "cup", "skiros:Scene-0")
    box = element("skiros:LargeBox-2", "box", "skiros:Scene-0")
    model.reset([element("skiros:Scene-0"), cup, box], "s0")
    _, before = model.snapshot()
    assert model.apply(event("s0", "s1", "add", relations=[("skiros:LargeBox-2", "skiros:contain",
                                                            "skiros:Product-1")])) == APPLIED
    assert model.get("skiros:Product-1").hasRelation("skiros:LargeBox-2", "skiros:contain", "-1")
    assert not before["skiros:Product-1"].hasRelation("skiros:LargeBox-2", "skiros:contain", "-1")
    assert model.apply(event("s1", "s2", "remove", relations=[("skiros:Scene-0", "skiros:contain",
                                                               "skiros:Product-1")])) == APPLIED
    assert not model.get("skiros:Product-1").hasRelation("skiros:Scene-0", "skiros:contain", "-1")


def test_messages_during_a_resync_apply_after_the_fetched_snapshot():
    model = SceneModel()
    model.begin_resync()
    model.apply(event("s0", "s1", "add", [element("skiros:Product-1")]))          # before the answer's snapshot
    model.apply(event("s1", "s2", "add", [element("skiros:Product-2")]))          # after it
    assert model.reset([element("skiros:Scene-0"), element("skiros:Product-1")], "s1") == APPLIED
    assert model.get("skiros:Product-2") is not None and model.snapshot_id == "s2"


def test_an_answer_newer_than_the_parked_messages_waits_for_its_snapshot():
    now = [0.0]
    model = SceneModel(wait_for_snapshot=3.0, clock=lambda: now[0])
    model.begin_resync()
    model.apply(event("s0", "s1", "add", [element("skiros:Product-1")]))
    model.reset([element("skiros:Scene-0"), element("skiros:Product-1"), element("skiros:Product-2")], "s2")
    assert not model.in_sync
    assert model.apply(event("s1", "s2", "add", [element("skiros:Product-2")])) == IGNORED   # reaches s2
    assert model.in_sync
    assert model.apply(event("s2", "s3", "add", [element("skiros:Product-3")])) == APPLIED
    model.begin_resync()
    model.reset([element("skiros:Scene-0")], "s9")
    now[0] = 10.0
    assert model.apply(event("s4", "s5")) == RESYNC              # s9 never came: read again


def test_tree_places_spatial_children_skills_and_orphans():
    scene = element("skiros:Scene-0")
    robot = element("cora:Robot-1", "robot", "skiros:Scene-0")
    arm = element("rparts:ArmDevice-2", "arm", "cora:Robot-1", "skiros:hasA")
    skill = element("skiros:Wait-3", "wait", "cora:Robot-1", "skiros:hasSkill")
    param = element("skiros:Parameter-4", "Duration", "skiros:Wait-3", "skiros:hasParam")
    lost = element("skiros:Product-5", "lost")
    tree = scene_tree({e.id: e for e in (scene, robot, arm, skill, param, lost)}, TreePredicates())
    assert tree["cora:Robot-1"] == ("skiros:Scene-0", "")
    assert tree["rparts:ArmDevice-2"] == ("cora:Robot-1", "")
    assert tree["skiros:Wait-3"] == ("cora:Robot-1", "skills")
    assert tree["skiros:Parameter-4"] == ("skiros:Wait-3", "")
    assert tree["skiros:Product-5"] == (None, "") and tree["skiros:Scene-0"] == (None, "")


def test_a_containment_cycle_does_not_hide_its_elements():
    a = element("skiros:Product-1", "a", "skiros:Product-2")
    b = element("skiros:Product-2", "b", "skiros:Product-1")
    tree = scene_tree({a.id: a, b.id: b})
    assert None in (tree[a.id][0], tree[b.id][0])
