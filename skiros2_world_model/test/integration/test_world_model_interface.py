"""Integration tests of OntologyInterface, WorldModelInterface and the CLI tools against the real server node.

One world model server (node ``wm``, a temporary workspace) serves the whole module; the last tests
restart it. The test process is a ROS node on the session's roscore (root conftest.py).
"""

import os
import subprocess
import sys

import pytest

from skiros2_common.testing import wait_for

TOOLS = ["view_scene", "simple_query", "load_scene", "save_scene", "edit_scene"]


class Server:
    """The world model server as a child process; restartable."""

    def __init__(self, master, workspace, log_dir):
        self.master = master
        self.workspace = workspace
        self.log_dir = log_dir
        self.proc = None
        self.starts = 0

    def start(self, timeout=60.0):
        from skiros2_common.testing import NodeProcess, clear_private_params

        self.starts += 1
        # private parameters of earlier test modules' /wm nodes stay on the session's parameter server
        clear_private_params("/wm")
        cmd = ["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
               f"_workspace_dir:={self.workspace}", "_verbose:=false", "_journal:=true",
               f"_journal_dir:={os.path.join(self.log_dir, 'journal')}", "_reasoners_pkgs:=[]"]
        self.proc = NodeProcess(cmd, dict(self.master.env), os.path.join(self.log_dir, f"wm{self.starts}.log")).start()
        self.proc.wait_for_services(["/wm/get", "/wm/modify", "/wm/ontology/modify", "/wm/scene/query_relations"],
                                    timeout)
        return self

    def stop(self):
        if self.proc is not None:
            self.proc.stop()
            self.proc = None

    def restart(self):
        self.stop()
        return self.start()


@pytest.fixture(scope="module")
def server(ros_node, tmp_path_factory):
    workspace = str(tmp_path_factory.mktemp("wm_workspace"))
    srv = Server(ros_node, workspace, str(tmp_path_factory.mktemp("wm_logs"))).start()
    yield srv
    srv.stop()


@pytest.fixture(scope="module")
def wmi(server):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    return WorldModelInterface("test_wmi")


@pytest.fixture(scope="module")
def cached(server):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    return WorldModelInterface("test_cached", make_cache=True)


def _product(label, **props):
    from skiros2_world_model.ros.world_model_interface import Element

    e = Element("skiros:Product", label)
    for k, v in props.items():
        e.setProperty(f"skiros:{k}", v)
    e.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    return e


def _until(predicate, timeout=5.0, period=0.01):
    return wait_for(predicate, timeout, period)


def _tool(name, *args, env=None, timeout=60):
    return subprocess.run(["rosrun", "skiros2_world_model", name, *args], capture_output=True, text=True,
                          timeout=timeout, env=env)


# --- ontology ------------------------------------------------------------------------------------
def test_ontology_queries(wmi):
    assert wmi.is_connected()
    rows = wmi.query_ontology("SELECT ?x WHERE { ?x rdfs:subClassOf skiros:Location . }")
    assert "skiros:Container" in rows
    full = wmi.query_ontology("SELECT ?x WHERE { ?x rdfs:subClassOf skiros:Location . }", cut_prefix=False)
    assert any("http://rvmi.aau.dk/ontologies/skiros.owl#Container" in r for r in full)
    subs = wmi.get_sub_classes("skiros:Location")
    assert subs[0] == "skiros:Location" and "skiros:Container" in subs and "skiros:GraspingPose" in subs
    direct = wmi.get_sub_classes("skiros:Location", recursive=False)
    assert "skiros:Container" in direct and "skiros:GraspingPose" not in direct
    props = wmi.get_sub_properties("skiros:spatiallyRelated")
    assert props[0] == "skiros:spatiallyRelated" and {"skiros:contain", "skiros:hasA"} <= set(props)
    assert wmi.get_super_class("skiros:Container") == "skiros:Location"
    assert wmi.get_datatype("skiros:PositionX") == "xsd:float"
    assert "skiros:test_robot" in wmi.get_individuals("sumo:Agent")
    assert "skiros:test_robot" not in wmi.get_individuals("sumo:Agent", recursive=False)
    assert wmi.get_type("skiros:test_robot") == "cora:Robot"
    assert "skiros:test_robot" in wmi.get_types("cora:Robot")
    assert wmi.get_triples("skiros:test_robot", "skiros:hasA") == ["skiros:test_robot skiros:hasA skiros:test_arm"]
    assert wmi.get_triples("skiros:test_robot", "skiros:hasA", "skiros:test_arm") == \
        ["skiros:test_robot skiros:hasA skiros:test_arm"]
    assert "skiros:test_arm" in wmi.get_triples(None, "skiros:hasA", "skiros:test_gripper")[0]


def test_hierarchy_is_memoised_and_refreshed_by_add_class(wmi):
    from skiros2_world_model.ros.ontology_interface import OntologyInterface

    wmi.get_sub_classes("skiros:Product")
    assert ("skiros:Product", True) in OntologyInterface._sub_classes_cache
    calls = []
    original = wmi._ontology_query
    wmi._ontology_query = lambda req: calls.append(req) or original(req)
    try:
        wmi.get_sub_classes("skiros:Product")
        assert calls == []
        assert wmi.add_class("skiros:TestMug", "skiros:Product")
        assert "skiros:TestMug" in wmi.get_sub_classes("skiros:Product")
    finally:
        wmi._ontology_query = original


def test_add_ontology(wmi):
    assert wmi.add_ontology("http://example.org/ontologies/client_test.owl")
    assert wmi.get_types("owl:Ontology")


def test_lock_and_unlock(wmi):
    assert wmi.lock()
    assert wmi.unlock()
    assert not wmi.unlock()


def test_bad_sparql_raises_wmexception_with_server_message(wmi):
    from skiros2_world_model.ros.world_model_interface import WmException

    with pytest.raises(WmException) as info:
        wmi.query_ontology("SELECT ?x WHERE { ?x rdfs:subClassOf ")
    assert info.value.server_message
    assert info.value.server_message in str(info.value)
    assert "/wm/ontology/query" in str(info.value)


def test_missing_service_says_what_to_start(ros_node):
    from skiros2_world_model.ros.ontology_interface import wait_for_services
    from skiros2_world_model.ros.world_model_interface import WmException

    with pytest.raises(WmException) as info:
        wait_for_services(["nowhere/wm/get"], 0.5)
    assert "/nowhere/wm/get" in str(info.value) and "world_model_server" in str(info.value)
    assert "waited 0.5 s" in str(info.value)  # it waited as long as it was told, then said so


# --- elements ------------------------------------------------------------------------------------
def test_add_get_update_resolve_remove(wmi):
    from skiros2_world_model.ros.world_model_interface import Element, WmException

    cup = _product("test_cup", Weight=0.25, ContainerState="Empty")
    assert wmi.add_element(cup) is cup
    assert cup.id.startswith("skiros:Product-") and wmi.is_scene_element(cup.id)
    got = wmi.get_element(cup.id)
    assert got.label == "test_cup" and got.getProperty("skiros:Weight").value == pytest.approx(0.25)
    assert got.getRelation("skiros:Scene-0", "skiros:contain", "-1") is not None

    got.setProperty("skiros:Weight", 0.5)
    got.label = "test_mug"
    assert wmi.update_element(got) == cup.id
    assert wmi.get_element(cup.id).getProperty("skiros:Weight").value == pytest.approx(0.5)
    props_only = wmi.get_element(cup.id)
    props_only.setProperty("skiros:ContainerState", "Full")
    assert wmi.update_element_properties(props_only) == cup.id
    after = wmi.get_element(cup.id)
    assert after.getProperty("skiros:ContainerState").value == "Full" and after.label == "test_mug"
    assert after.getRelation("skiros:Scene-0", "skiros:contain", "-1") is not None

    assert [e.id for e in wmi.resolve_elements(Element("skiros:Product", "test_mug"))] == [cup.id]
    assert cup.id in [e.id for e in wmi.resolve_elements(Element("sumo:Object"))]
    template = Element("skiros:Product")
    template.setProperty("skiros:ContainerState", "Full")
    assert cup.id in [e.id for e in wmi.resolve_elements(template)]
    assert wmi.resolve_element(Element("skiros:Product", "no such label")) is None

    assert wmi.update_element(Element("skiros:Product", "abstract")) == -1
    assert wmi.remove_element(cup) == 1
    assert cup.id == ""
    with pytest.raises(WmException) as info:
        wmi.get_element(after.id)
    assert info.value.server_message


def test_add_elements_resolves_local_relations(wmi):
    from skiros2_world_model.ros.world_model_interface import Element

    box = Element("skiros:LargeBox", "test_box")
    box.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    part = Element("skiros:Part", "test_part")
    box.addRelation("-1", "skiros:contain", part)
    wmi.add_element(box)
    assert box.id and part.id, "the child was added too"
    assert box.getRelation("-1", "skiros:contain", part.id) is not None
    assert part.getRelation(box.id, "skiros:contain", "-1") is not None
    stored = wmi.get_element(part.id)
    assert stored.getRelation(box.id, "skiros:contain", "-1") is not None
    assert wmi.get_element(box.id).getRelation("-1", "skiros:contain", part.id) is not None
    assert [e.id for e in wmi.get_branch(box.id)] == [box.id, part.id]
    # a full update of the parent keeps the relation to the child
    wmi.update_element(box)
    assert wmi.get_element(part.id).getRelation(box.id, "skiros:contain", "-1") is not None
    wmi.remove_element(box)
    assert wmi.resolve_element(Element("skiros:Part", "test_part")) is None, "removed recursively"


def test_one_interface_shared_by_threads(wmi):
    import threading

    cups = [wmi.add_element(_product(f"test_thread_cup{i}", Weight=0.0)) for i in range(4)]
    errors = []

    def work(cup):
        try:
            for i in range(30):
                e = wmi.get_element(cup.id)
                e.setProperty("skiros:Weight", float(i))
                wmi.update_element_properties(e)
                assert wmi.resolve_element(wmi.Element("skiros:Product", cup.label)).id == cup.id
        except Exception as e:  # noqa: BLE001 - collected for the assertion below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(c,)) for c in cups]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert errors == []
    assert [wmi.get_element(c.id).getProperty("skiros:Weight").value for c in cups] == [29.0] * 4
    for c in cups:
        wmi.remove_element(c)


def test_scene(wmi, server):
    import rospy

    elements, snapshot = wmi.get_scene()
    assert elements[0].id == "skiros:Scene-0" and snapshot
    rospy.set_param("wm/init_scene", "")
    assert wmi.get_scene_name() == ""
    assert wmi.is_scene_element("skiros:Scene-0") and not wmi.is_scene_element("skiros:blank_scene")
    assert not wmi.is_scene_element("-1")


def test_relations(wmi):
    from skiros2_world_model.ros.world_model_interface import WmException

    box = wmi.add_element(_product("test_rel_box"))
    cup = wmi.add_element(_product("test_rel_cup"))
    assert wmi.get_relations(box.id, "skiros:contain", cup.id) == []
    assert wmi.set_relation(box.id, "skiros:contain", cup.id)
    assert wmi.get_relations(box.id, "skiros:contain", cup.id) == \
        [{"src": box.id, "type": "skiros:contain", "dst": cup.id}]
    # super-property: the actual predicate is named
    assert wmi.get_relations(box.id, "skiros:spatiallyRelated", cup.id) == \
        [{"src": box.id, "type": "skiros:contain", "dst": cup.id}]
    assert wmi.get_relations(box.id, "skiros:hasA", cup.id) == []
    # a wildcard goes to scene/query_relations
    found = wmi.get_relations("", "skiros:contain", cup.id)
    assert found and all(r["type"] == "skiros:contain" for r in found)
    assert wmi.check_relation(box, "skiros:contain", cup, True, False)
    assert wmi.check_relation(cup, "skiros:contain", box, False, False)
    assert wmi.set_relation(box.id, "skiros:contain", cup.id, False)
    assert wmi.get_relations(box.id, "skiros:contain", cup.id) == []
    # the server answers ok=False (its reason goes to its log only): the client returns it
    assert wmi.set_relation(box.id, "skiros:noSuchPredicate", cup.id) is False
    with pytest.raises(WmException) as info:
        wmi.get_relations(box.id, "skiros:noSuchPredicate", "")
    assert info.value.server_message
    wmi.remove_element(box.id)
    wmi.remove_element(cup.id)


@pytest.fixture(scope="module")
def robot_in_scene(wmi):
    """The template skiros:test_robot instanciated recursively into skiros:Scene-0 (once per module)."""
    return wmi.instanciate("skiros:test_robot", recursive=True,
                           relations=[{"src": "skiros:Scene-0", "type": "skiros:contain", "dst": "-1"}])


def test_instanciate_test_robot_recursively(wmi, robot_in_scene):
    robot = robot_in_scene
    assert robot.type == "cora:Robot" and robot.label == "skiros:test_robot"
    branch = wmi.get_branch(robot.id, "skiros:hasA")
    types = {e.type: e for e in branch}
    assert set(types) == {"cora:Robot", "rparts:ArmDevice", "rparts:GripperEffector", "skiros:DepthCamera"}
    arm = types["rparts:ArmDevice"]
    assert wmi.get_relations(robot.id, "skiros:hasA", arm.id)
    assert wmi.get_relations(arm.id, "skiros:hasA", types["rparts:GripperEffector"].id)
    assert wmi.get_relations(arm.id, "skiros:hasA", types["skiros:DepthCamera"].id)
    assert types["rparts:GripperEffector"].getProperty("skiros:ContainerState").value == "Empty"
    assert wmi.get_element(robot.id).getProperty("skiros:SkillMgr").value == "/test_robot"
    assert wmi.get_relations("skiros:Scene-0", "skiros:contain", robot.id)
    # a second instance is complete too (no leftovers of the first call's anti-loop set)
    robot2 = wmi.instanciate("skiros:test_robot", recursive=True)
    assert len(wmi.get_branch(robot2.id, "skiros:hasA")) == 4
    wmi.remove_element(robot2)


def test_abstract_relation_check_uses_the_templates(wmi, robot_in_scene):
    robot = wmi.resolve_element(wmi.Element("cora:Robot", "skiros:test_robot"))
    arm = wmi.resolve_element(wmi.Element("rparts:ArmDevice", "skiros:test_arm"))
    camera = wmi.resolve_element(wmi.Element("skiros:DepthCamera", "skiros:test_camera"))
    assert wmi.check_relation(robot, "skiros:hasA", arm, True, True)
    assert wmi.check_relation(robot, "skiros:hasA", camera, False, True)
    assert wmi.check_relation(wmi.Element("cora:Robot", "skiros:test_robot"), "skiros:hasA",
                              wmi.Element("rparts:ArmDevice", "skiros:test_arm"), True, True)


def test_relations_owned_by_a_reasoner(wmi):
    from skiros2_common.core import world_element
    from skiros2_common.core.discrete_reasoner import DiscreteReasoner

    class NearReasoner(DiscreteReasoner):
        def hasData(self, element, get_code):
            return False

        def getData(self, element, get_code):
            return None

        def setData(self, element, data, set_code):
            pass

        def getAssociatedRelations(self):
            return [":testNear"]

        def computeRelations(self, sub, obj, with_metrics=False):
            return [":testNear"] if sub.label.startswith("near") and obj.label.startswith("near") else [":testFar"]

    registry = world_element.reasoners
    registry.ensure_loaded()
    reasoner = NearReasoner()
    registry.register(reasoner)
    try:
        a = wmi.add_element(_product("near_a"))
        b = wmi.add_element(_product("near_b"))
        c = wmi.add_element(_product("far_c"))
        assert wmi.get_reasoner(":testNear") is reasoner and wmi.get_reasoner("NearReasoner") is reasoner
        with pytest.raises(KeyError):
            wmi.get_reasoner(":noReasonerHasThis")
        assert wmi.get_relations(a.id, ":testNear", b.id) == [{"src": a.id, "type": ":testNear", "dst": b.id}]
        assert wmi.get_relations(a.id, ":testNear", c.id) == []
        assert wmi.get_reasoner_relations(a, ":testNear", b.id) == [{"src": a.id, "type": ":testNear", "dst": b.id}]
        assert wmi.check_relation(a, ":testNear", c, False, False)
        for e in (a, b, c):
            wmi.remove_element(e)
    finally:
        registry.by_name.pop("NearReasoner", None)
        registry.by_relation.pop(":testNear", None)


def test_grounding_against_the_server(wmi, robot_in_scene):
    from skiros2_common.core.params import ParamHandler, ParamTypes
    from skiros2_world_model.ros.world_model_interface import Element

    robot = wmi.resolve_element(Element("cora:Robot", "skiros:test_robot"))
    assert robot is not None and robot.id == robot_in_scene.id
    ph = ParamHandler()
    ph.addParam("Robot", Element("cora:Robot"), ParamTypes.Inferred)
    arm = Element("rparts:ArmDevice")
    arm.addRelation("Robot", "skiros:hasA", "-1")
    ph.addParam("Arm", arm, ParamTypes.Inferred)
    camera = Element("skiros:DepthCamera")
    camera.setProperty("skiros:StateProperty", "Idle")
    ph.addParam("Camera", camera, ParamTypes.Inferred)
    matches = wmi._resolve_elements2(["Robot", "Arm", "Camera"], ph)
    assert set(matches) == {("Robot", "Arm"), "Camera"}
    pair = matches[("Robot", "Arm")][0]
    assert pair[0].id == robot.id and wmi.get_relations(robot.id, "skiros:hasA", pair[1].id)
    assert wmi.ground_params(["Robot", "Arm", "Camera"], ph)
    assert ph["Robot"].value.id == robot.id and ph["Camera"].value.type == "skiros:DepthCamera"
    missing = ParamHandler()
    missing.addParam("Thing", Element("skiros:LargeBox", "no such box"), ParamTypes.Inferred)
    assert not wmi.ground_params(["Thing"], missing)


def test_bad_input_raises_wmexception_with_server_message(wmi):
    from skiros2_world_model.ros.world_model_interface import Element, WmException

    for call in (lambda: wmi.get_element("skiros:Product-987654"),
                 lambda: wmi.add_element(Element("skiros:NoSuchClass", "x")),
                 lambda: wmi.get_template_element("skiros:no_such_template"),
                 lambda: wmi.remove_element("skiros:Product-987654")):
        with pytest.raises(WmException) as info:
            call()
        assert info.value.server_message and info.value.server_message in str(info.value)
        assert info.value.service.startswith("/wm/")
    # a request that cannot be serialized: refused here, and the persistent connection stays usable
    with pytest.raises(WmException) as info:
        wmi.get_element(12345)
    assert "serialized" in str(info.value) and info.value.server_message is None
    assert wmi.get_element("skiros:Scene-0").id == "skiros:Scene-0"


def test_load_and_save(wmi, server):
    cup = wmi.add_element(_product("test_saved_cup"))
    assert wmi.save("saved_scene.turtle")
    assert os.path.exists(os.path.join(server.workspace, "saved_scene.turtle"))
    wmi.remove_element(cup.id)
    assert wmi.load("saved_scene.turtle")
    assert wmi.get_element(cup.id).label == "test_saved_cup"
    # the server answers ok=False for a missing file or one outside the workspace (no message)
    assert wmi.load("no_such_scene.turtle") is False
    assert wmi.load("../outside.turtle") is False
    with open(os.path.join(server.workspace, "broken.turtle"), "w") as f:
        f.write("@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .\nskiros:x skiros:y \n")
    assert wmi.load("broken.turtle") is False
    assert wmi.get_element(cup.id).label == "test_saved_cup", "a refused load leaves the scene as it was"


# --- monitor and cache -----------------------------------------------------------------------------
def test_monitor_callback(wmi):
    seen = []
    wmi.set_monitor_cb(seen.append)
    try:
        _until(lambda: wmi._hub._subscriber.get_num_connections() > 0)
        cup = wmi.add_element(_product("test_monitor_cup"))
        assert _until(lambda: any(m.action == "add" and any(e.id == cup.id for e in m.elements) for m in seen))
        chain = [m for m in seen if m.prev_snapshot_id]
        assert all(b.prev_snapshot_id == a.snapshot_id for a, b in zip(chain, chain[1:], strict=False))
        wmi.remove_element(cup.id)
    finally:
        wmi.set_monitor_cb(None)


def test_cache_follows_changes_of_another_client(cached):
    """The other client is another process (edit_scene); its changes reach the cache through wm/monitor only."""
    from skiros2_world_model.ros.world_model_interface import WmException

    cache = cached.cache
    _until(lambda: cached._hub._subscriber.get_num_connections() > 0)
    res = _tool("edit_scene", "add", "skiros:Product", "test_cache_cup", "-p", "skiros:Weight=1.0")
    assert res.returncode == 0, res.stderr
    eid = res.stdout.strip()
    # the add message puts the element into the cache: no service call needed to read it
    assert _until(lambda: eid in cache)
    hits = cache.hits
    assert cached.get_element(eid).getProperty("skiros:Weight").value == pytest.approx(1.0)
    assert cache.hits == hits + 1

    res = _tool("edit_scene", "set", eid, "-p", "skiros:Weight=2.0")
    assert res.returncode == 0, res.stderr
    assert _until(lambda: eid in cache and cache.get(eid).getProperty("skiros:Weight").value == pytest.approx(2.0))
    hits = cache.hits
    assert cached.get_element(eid).getProperty("skiros:Weight").value == pytest.approx(2.0)
    assert cache.hits == hits + 1

    res = _tool("edit_scene", "remove", eid)
    assert res.returncode == 0, res.stderr
    assert _until(lambda: eid not in cache)
    with pytest.raises(WmException):
        cached.get_element(eid)


def test_cache_reads_its_own_writes(cached):
    cup = cached.add_element(_product("test_own_cup", Weight=1.0))
    for weight in (2.0, 3.0, 4.0):
        e = cached.get_element(cup.id)
        e.setProperty("skiros:Weight", weight)
        cached.update_element(e)
        assert cached.get_element(cup.id).getProperty("skiros:Weight").value == pytest.approx(weight)
    cached.remove_element(cup.id)


def test_warm_cache_get_element_asks_no_service(cached, wmi, monkeypatch):
    """A warm get_element is answered from the cache: /wm/get is not called (its speed: bench_world_model.py)."""
    cup = wmi.add_element(_product("test_fast_cup", Weight=1.0, SizeX=0.1, SizeY=0.1, SizeZ=0.1,
                                   ContainerState="Empty"))
    assert _until(lambda: cached.get_element(cup.id) is not None and cup.id in cached.cache)
    calls = []
    real = cached._get_srv
    monkeypatch.setattr(cached, "_get_srv", lambda req: calls.append(req) or real(req))
    for _ in range(50):
        assert cached.get_element(cup.id).getProperty("skiros:Weight").value == 1.0
    assert calls == []
    from skiros2_world_model.ros.world_model_interface import WmException

    with pytest.raises(WmException):              # the spy sees what is not in the cache: one call
        cached.get_element("skiros:Product-987654")
    assert len(calls) == 1
    wmi.remove_element(cup.id)


def test_gap_in_the_chain_clears_the_cache(cached, wmi):
    import rospy

    import skiros2_msgs.msg as msgs

    cup = wmi.add_element(_product("test_gap_cup"))
    assert _until(lambda: cached.get_element(cup.id) is not None and cup.id in cached.cache)
    clears = cached.cache.clear_count
    pub = rospy.Publisher("/wm/monitor", msgs.WmMonitor, queue_size=1)
    try:
        assert _until(lambda: pub.get_num_connections() > 0)
        pub.publish(msgs.WmMonitor(prev_snapshot_id="not-in-the-chain", snapshot_id="fake", action="update"))
        assert _until(lambda: cached.cache.clear_count > clears)
        assert cup.id not in cached.cache
    finally:
        pub.unregister()
    # the next real change re-synchronises the cache
    wmi.remove_element(cup.id)
    other = wmi.add_element(_product("test_gap_cup2"))
    assert _until(lambda: cached.get_element(other.id) is not None and other.id in cached.cache)
    wmi.remove_element(other.id)


# --- CLI tools -------------------------------------------------------------------------------------
@pytest.mark.parametrize("tool", TOOLS)
def test_tool_help(tool):
    res = _tool(tool, "--help")
    assert res.returncode == 0, res.stderr
    assert "usage:" in res.stdout and "Traceback" not in res.stderr


def test_tools_against_the_server(server, wmi):
    res = _tool("view_scene")
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines()[0].startswith("skiros:Scene-0")

    res = _tool("simple_query", "SELECT ?x WHERE { ?x rdfs:subClassOf skiros:Location . }")
    assert res.returncode == 0, res.stderr
    assert "skiros:Container" in res.stdout.splitlines()
    res = _tool("simple_query", "SELECT ?x WHERE { ?x ")
    assert res.returncode == 1 and "error" in res.stderr and "Traceback" not in res.stderr

    res = _tool("edit_scene", "add", "skiros:Product", "cli_cup", "-p", "skiros:Weight=0.7",
                "-p", 'skiros:ContainerState="Empty"')
    assert res.returncode == 0, res.stderr
    eid = res.stdout.strip()
    e = wmi.get_element(eid)
    assert e.label == "cli_cup" and e.getProperty("skiros:Weight").value == pytest.approx(0.7)
    assert e.getRelation("skiros:Scene-0", "skiros:contain", "-1") is not None
    res = _tool("view_scene", "--verbose")
    assert eid in res.stdout and "skiros:Weight = 0.7" in res.stdout
    res = _tool("edit_scene", "set", eid, "-p", "skiros:Weight=0.9")
    assert res.returncode == 0 and wmi.get_element(eid).getProperty("skiros:Weight").value == pytest.approx(0.9)
    res = _tool("edit_scene", "remove", eid)
    assert res.returncode == 0, res.stderr
    assert wmi.resolve_element(wmi.Element("skiros:Product", "cli_cup")) is None
    res = _tool("edit_scene", "remove", eid)
    assert res.returncode == 1 and eid in res.stderr and "Traceback" not in res.stderr

    res = _tool("save_scene", "cli_scene.turtle")
    assert res.returncode == 0, res.stderr
    assert os.path.exists(os.path.join(server.workspace, "cli_scene.turtle"))
    res = _tool("load_scene", "cli_scene.turtle")
    assert res.returncode == 0, res.stderr


def test_relative_names_follow_the_namespace(server, tmp_path):
    """A world model in a namespace serves the clients of that namespace (relative names wm/...)."""
    from skiros2_common.testing import NodeProcess

    cmd = ["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm", "__ns:=/ns_test",
           f"_workspace_dir:={tmp_path}", "_journal:=false"]
    proc = NodeProcess(cmd, dict(server.master.env), str(tmp_path / "wm_ns.log")).start()
    try:
        env = dict(os.environ, ROS_NAMESPACE="/ns_test")
        res = _tool("edit_scene", "--timeout", "30", "add", "skiros:Product", "ns_cup", env=env)
        assert res.returncode == 0, res.stderr + proc.output()[-2000:]
        res = _tool("view_scene", env=env)
        assert res.returncode == 0 and "ns_cup" in res.stdout
        res = _tool("view_scene")
        assert res.returncode == 0 and "ns_cup" not in res.stdout, "the default world model is another one"
    finally:
        proc.stop()


def test_tools_without_a_world_model(server):
    from skiros2_common.testing import free_port

    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")
    res = _tool("view_scene", env=env)
    assert res.returncode == 3 and "roscore" in res.stderr and "Traceback" not in res.stderr
    env = dict(os.environ, ROS_NAMESPACE="/nowhere")
    res = _tool("simple_query", "--timeout", "0.5", "SELECT ?x WHERE { ?x a owl:Class }", env=env)
    assert res.returncode == 3, res.stderr
    assert "/nowhere/wm/" in res.stderr and "world_model_server_node" in res.stderr
    assert "Traceback" not in res.stderr


# --- restart (last: these restart the module's server) ----------------------------------------------
def test_call_during_a_crash_waits_for_the_respawned_server(server, wmi, cached):
    import signal
    import threading

    from skiros2_world_model.ros.world_model_interface import WmException

    cup = wmi.add_element(_product("test_crash_cup"))
    wmi.get_element(cup.id)
    before = wmi._get_srv.reconnections
    os.killpg(server.proc.pid, signal.SIGKILL)
    server.proc.proc.wait(10)
    # nobody restarts it: the call fails after the timeout, saying what to start
    wmi.wait_timeout = 0.5
    try:
        with pytest.raises(WmException) as info:
            wmi.get_element(cup.id)
        assert "/wm/get" in str(info.value) and "world_model_server_node" in str(info.value)
    finally:
        wmi.wait_timeout = 20.0
    # a respawn within the timeout: the same call succeeds on a new connection
    respawn = threading.Timer(0.3, server.start)
    respawn.start()
    try:
        assert wmi.get_element(cup.id).label == "test_crash_cup", "the journal kept the acknowledged add"
    finally:
        respawn.join()
    assert wmi._get_srv.reconnections >= before + 1
    assert _until(lambda: cached.get_element(cup.id) is not None)
    wmi.remove_element(cup.id)


def test_reconnects_after_the_server_restarts(server, wmi, cached):
    cup = wmi.add_element(_product("test_restart_cup"))
    assert wmi.get_element(cup.id).label == "test_restart_cup"
    before = wmi._get_srv.reconnections
    server.restart()
    scene, _ = wmi.get_scene()
    assert scene[0].id == "skiros:Scene-0"
    assert wmi._get_srv.reconnections == before + 1
    assert cached.get_element("skiros:Scene-0").id == "skiros:Scene-0"
    # the connection is persistent again: later calls need no reconnection
    wmi.get_element("skiros:Scene-0")
    assert wmi._get_srv.reconnections == before + 1


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
