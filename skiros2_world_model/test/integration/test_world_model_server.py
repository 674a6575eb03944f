"""Integration tests of the world model server node (``world_model_server_node``) through its ROS services.

One server for the module (started with rosrun on the session's roscore, stopped by PID); the tests talk to it
with rospy.ServiceProxy and the skiros2_msgs services directly. The SIGKILL test launches the skiros2
world_model_server.launch (in its own namespace) and kills the node by PID.
"""

import os
import signal
import threading
import xmlrpc.client

import pytest

from skiros2_common.testing import wait_for

WORKSPACE_ONTOLOGY = """@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .
@prefix lab: <http://example.org/lab.owl#> .
<http://example.org/lab.owl> a owl:Ontology .
lab:Mug a owl:Class ; rdfs:subClassOf skiros:Product .
"""

BAD_SCENE = """@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .

skiros:Scene-0 a owl:NamedIndividual , skiros:Scene ;
    skiros:FrameId "map"
skiros:Product-1 a owl:NamedIndividual .
"""

INIT_SCENE = """@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
skiros:Scene-0 a owl:NamedIndividual, skiros:Scene ; rdfs:label "init" ; skiros:FrameId "map" ;
    skiros:contain skiros:LargeBox-40 .
skiros:LargeBox-40 a owl:NamedIndividual, skiros:LargeBox ; rdfs:label "init-box" .
"""

MEMORY = """@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
skiros:cup a owl:NamedIndividual, skiros:Product ; rdfs:label "cup" ; skiros:Weight 0.3 .
"""

WRAPPER_LAUNCH = """<launch>
  <group ns="respawn">
    <include file="$(find skiros2)/launch/world_model_server.launch">
      <arg name="workspace_dir" value="{workspace}"/>
      <arg name="verbose" value="false"/>
    </include>
  </group>
</launch>
"""


# --- fixtures and helpers ------------------------------------------------------------------------------------------


class Client:
    """Persistent proxies to every service of a world model server (one per thread)."""

    def __init__(self, ns="/wm"):
        import rospy
        from std_srvs.srv import SetBool

        import skiros2_msgs.srv as srvs

        def proxy(name, cls):
            return rospy.ServiceProxy(f"{ns}/{name}", cls, persistent=True)

        self.get_srv = proxy("get", srvs.WmGet)
        self.modify_srv = proxy("modify", srvs.WmModify)
        self.set_relation_srv = proxy("scene/set_relation", srvs.WmSetRelation)
        self.query_relations_srv = proxy("scene/query_relations", srvs.WmQueryRelations)
        self.load_and_save_srv = proxy("load_and_save", srvs.WoLoadAndSave)
        self.query_srv = proxy("ontology/query", srvs.WoQuery)
        self.onto_modify_srv = proxy("ontology/modify", srvs.WoModify)
        self.lock_srv = proxy("lock", SetBool)

    def get(self, action, element=None, relation_filter="", type_filter="", context="scene"):
        import skiros2_msgs.msg as msgs

        return self.get_srv(action=action, context=context, element=element or msgs.WmElement(),
                            relation_filter=relation_filter, type_filter=type_filter)

    def element(self, eid):
        import skiros2_msgs.msg as msgs
        from skiros2_common.ros.utils import msg2element

        return msg2element(self.get("get", msgs.WmElement(id=eid)).elements[0])

    def modify(self, action, elements, relation_filter="", type_filter="", author="test", raw=False):
        from skiros2_common.ros.utils import element2msg, msg2element

        messages = elements if raw else [element2msg(e) for e in elements]
        response = self.modify_srv(author=author, action=action, relation_filter=relation_filter,
                                   type_filter=type_filter, context="scene", elements=messages)
        return [msg2element(m) for m in response.elements]

    def add(self, e):
        return self.modify("add", [e])[0]

    def scene(self):
        """Everything observable of the scene: {id: (type, label, properties, relations)}."""
        import skiros2_msgs.msg as msgs
        from skiros2_common.ros.utils import msg2element

        found = {}
        for m in self.get("get_recursive", msgs.WmElement(id="skiros:Scene-0"), "", "").elements:
            e = msg2element(m)
            found[e.id] = (e.type, e.label, {p.key: list(p.values) for p in e.properties},
                           sorted((r["src"], r["type"], r["dst"]) for r in e.getRelations()))
        return found

    def relations(self, s, p, o):
        import skiros2_msgs.msg as msgs

        response = self.query_relations_srv(relation=msgs.Relation(subjectId=s, predicate=p, objectId=o))
        return sorted((r.subjectId, r.predicate, r.objectId) for r in response.matches)

    def set_relation(self, s, p, o, value=True):
        import skiros2_msgs.msg as msgs

        return self.set_relation_srv(author="test", relation=msgs.Relation(subjectId=s, predicate=p, objectId=o),
                                     value=value).ok


def product(label, parent="skiros:Scene-0", weight=1.5, etype="skiros:Product"):
    from skiros2_common.core.world_element import Element

    e = Element(etype, label)
    e.setProperty("skiros:Weight", weight)
    for axis in "XYZ":
        e.setProperty("skiros:Size" + axis, 0.1)
    e.setProperty("skiros:ContainerState", "Empty")
    if parent:
        e.addRelation(parent, "skiros:contain", "-1")
    return e


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    ws = tmp_path_factory.mktemp("wm_workspace")
    (ws / "lab.ttl").write_text(WORKSPACE_ONTOLOGY)
    (ws / "bad.turtle").write_text(BAD_SCENE)
    (ws / "mem.turtle").write_text(MEMORY)
    (ws / "init.turtle").write_text(INIT_SCENE)
    return ws


@pytest.fixture(scope="module")
def server(ros_node, workspace, tmp_path_factory):
    """A world model server node for the module."""
    import rospy

    from skiros2_common.testing import NodeProcess

    journal = tmp_path_factory.mktemp("wm_journal")
    log = tmp_path_factory.mktemp("wm_log") / "wm.log"
    _forget_params("/wm")  # private parameters of other modules' /wm nodes stay on the session's server
    proc = NodeProcess(["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                        f"_workspace_dir:={workspace}", f"_journal_dir:={journal}",
                        "_reasoners_pkgs:=[skiros2_std_reasoners]", "_load_contexts:=[memory mem.turtle]",
                        "_init_scene:=init.turtle"], dict(ros_node.env), str(log)).start()
    try:
        rospy.wait_for_service("/wm/get", timeout=30.0)
    except rospy.ROSException:
        proc.stop()
        pytest.fail(f"the world model server did not start:\n{open(log).read()}")
    yield proc
    proc.stop()
    _forget_params("/wm")


def _forget_params(ns):
    import rospy

    if rospy.has_param(ns):
        rospy.delete_param(ns)


@pytest.fixture(scope="module")
def client(server):
    return Client()


@pytest.fixture(scope="module")
def monitor(server):
    """Every /wm/monitor message since the server started (the latched one included)."""
    import rospy

    import skiros2_msgs.msg as msgs

    received = []
    sub = rospy.Subscriber("/wm/monitor", msgs.WmMonitor, received.append, queue_size=1000)
    assert wait_for(lambda: received), "no latched monitor message"
    yield received
    sub.unregister()


def assert_alive_and_unchanged(client, before):
    assert client.scene() == before


# --- start-up, get ----------------------------------------------------------------------------------------------------

def test_startup(server, client):
    import rosservice

    names = set(rosservice.get_service_list())
    for name in ("get", "modify", "scene/set_relation", "scene/query_relations", "load_and_save",
                 "ontology/query", "ontology/modify", "lock"):
        assert f"/wm/{name}" in names
    root = client.element("skiros:Scene-0")
    assert root.type == "skiros:Scene" and root.getProperty("skiros:FrameId").value == "map"
    assert root.label == "init" and client.element("skiros:LargeBox-40").label == "init-box"  # ~init_scene
    out = server.output()
    assert "World model ready in" in out and "ontology files" in out
    assert "holds no reasoner" in out or "Loaded reasoner" in out  # the default reasoner package loads or warns


def test_get_actions(client):
    import skiros2_msgs.msg as msgs
    from skiros2_common.ros.utils import element2msg, msg2element

    a = client.add(product("get-a"))
    b = client.add(product("get-b", parent=a.id))
    response = client.get("get", msgs.WmElement(id=a.id))
    assert response.snapshot_id and [m.id for m in response.elements] == [a.id]
    template = msg2element(client.get("get_template", msgs.WmElement(label="skiros:test_robot")).elements[0])
    assert template.type == "cora:Robot" and template.getProperty("skiros:Template").value == "skiros:test_robot"
    ids = [m.id for m in client.get("get_recursive", msgs.WmElement(id=a.id), "skiros:sceneProperty").elements]
    assert ids == [a.id, b.id]
    from skiros2_common.core.world_element import Element

    found = client.get("resolve", element2msg(Element("skiros:Product", "get-b"))).elements
    assert [m.id for m in found] == [b.id]
    with_prop = Element("skiros:Product")
    with_prop.setProperty("skiros:Weight", 1.5)
    assert {a.id, b.id} <= {m.id for m in client.get("resolve", element2msg(with_prop)).elements}


def test_workspace_ontology_is_loaded(client):
    from skiros2_common.core.world_element import Element

    mug = client.add(product("mug", etype="lab:Mug"))
    assert mug.id.startswith("lab:Mug-")
    import skiros2_common.ros.utils as utils

    found = client.get("resolve", utils.element2msg(Element("skiros:Product", "mug"))).elements
    assert [m.id for m in found] == [mug.id]  # resolve by a super class finds it


def test_load_contexts(client):
    import skiros2_msgs.msg as msgs
    import skiros2_msgs.srv as srvs
    from skiros2_common.ros.utils import element2msg, msg2element

    cup = msg2element(client.get("get", msgs.WmElement(id="skiros:cup"), context="memory").elements[0])
    assert cup.label == "cup" and cup.getProperty("skiros:Weight").value == 0.3
    response = client.modify_srv(srvs.WmModifyRequest(author="test", action="add", context="memory",
                                                      elements=[element2msg(product("cup", parent=""))]))
    assert response.elements[0].id == "skiros:cup_1"  # ids from labels outside the scene
    assert "skiros:cup_1" not in client.scene()


# --- modify -----------------------------------------------------------------------------------------------------------

def test_modify_actions(client):
    from skiros2_common.core.world_element import Element

    a = client.add(product("mod-a"))
    assert a.id.startswith("skiros:Product-") and a.hasRelation("skiros:Scene-0", "skiros:contain", "-1")
    e = client.element(a.id)
    e.label = "mod-a2"
    e.setProperty("skiros:Weight", [2.0, 3.0])  # multi-valued properties are kept
    e.setProperty("skiros:Extra", {"dict": [1, 2]})  # dict values are kept
    (updated,) = client.modify("update", [e])
    assert updated.label == "mod-a2" and updated.getProperty("skiros:Weight").values == [2.0, 3.0]
    got = client.element(a.id)
    assert got.getProperty("skiros:Extra").value == {"dict": [1, 2]}
    props = Element("skiros:Product", "mod-a3", a.id)
    props.setProperty("skiros:Weight", 4.0)
    (updated,) = client.modify("update_properties", [props])
    got = client.element(a.id)
    assert got.label == "mod-a3" and got.getProperty("skiros:Weight").values == [4.0]
    assert got.hasRelation("skiros:Scene-0", "skiros:contain", "-1")  # relations untouched
    child = client.add(product("mod-child", parent=a.id))
    echoed = client.modify("remove_recursive", [Element("skiros:Product", "", a.id)], "skiros:sceneProperty")
    assert [x.id for x in echoed] == [a.id]
    assert a.id not in client.scene() and child.id not in client.scene()
    b = client.add(product("mod-b"))
    client.modify("remove", [b])
    assert b.id not in client.scene()


def test_relations(client):
    a = client.add(product("rel-a"))
    b = client.add(product("rel-b", parent=a.id))
    assert client.set_relation(a.id, "skiros:hasA", b.id)
    assert client.relations(a.id, "skiros:hasA", b.id) == [(a.id, "skiros:hasA", b.id)]
    assert client.relations(a.id, "skiros:spatiallyRelated", b.id) == [
        (a.id, "skiros:contain", b.id), (a.id, "skiros:hasA", b.id)]
    assert (a.id, "skiros:contain", b.id) in client.relations(a.id, "skiros:sceneProperty", "")
    assert client.relations("", "skiros:contain", b.id) == [(a.id, "skiros:contain", b.id)]
    assert client.relations("-1", "skiros:contain", b.id) == []
    assert client.set_relation(a.id, "skiros:hasA", b.id, False)
    assert client.relations(a.id, "skiros:hasA", b.id) == []


def test_monitor_chain(client, monitor):
    from skiros2_common.core.world_element import Element

    start = len(monitor)
    a = client.add(product("mon-a"))
    client.modify("update_properties", [client.element(a.id)])
    client.set_relation("skiros:Scene-0", "skiros:hasA", a.id)
    client.modify("remove", [Element("skiros:Product", "", a.id)])

    def about_a(m):
        return any(e.id == a.id for e in m.elements) or any(a.id in (r.subjectId, r.objectId) for r in m.relation)

    assert wait_for(lambda: sum(map(about_a, monitor[start:])) >= 7)
    new = monitor[start:]
    new = new[next(i for i, m in enumerate(new) if about_a(m)):]  # messages of earlier tests still arriving go
    actions = [(m.action, [e.id for e in m.elements], [(r.subjectId, r.predicate, r.objectId) for r in m.relation])
               for m in new]
    assert actions[:3] == [("add", [], [("skiros:Scene-0", "skiros:contain", a.id)]), ("add", [a.id], []),
                           ("update", [a.id], [])]
    assert actions[3] == ("add", [], [("skiros:Scene-0", "skiros:hasA", a.id)])
    assert actions[-1] == ("remove", [a.id], [])
    for previous, current in zip(monitor, monitor[1:], strict=False):
        assert current.prev_snapshot_id == previous.snapshot_id
    assert all(m.author == "test" for m in new)
    import skiros2_msgs.msg as msgs

    assert client.get("get", msgs.WmElement(id="skiros:Scene-0")).snapshot_id == monitor[-1].snapshot_id


# --- load and save, ontology ------------------------------------------------------------------------------------------

def test_load_and_save(client, monitor, workspace):
    a = client.add(product("saved"))
    assert client.load_and_save_srv(action="save", filename="scenes/test.turtle", context="scene").ok
    assert (workspace / "scenes" / "test.turtle").is_file()
    saved = client.scene()
    client.modify("remove", [a])
    count = len(monitor)
    assert client.load_and_save_srv(action="load", filename="scenes/test.turtle", context="scene").ok
    assert client.scene() == saved
    assert wait_for(lambda: any(m.action == "reset" for m in monitor[count:]))
    # an absolute path inside the workspace is fine
    assert client.load_and_save_srv(action="save", filename=str(workspace / "abs.turtle"), context="scene").ok


def test_ontology_query(client):
    a = client.add(product("q-a"))
    answer = client.query_srv(query_string="SELECT ?x WHERE { ?x rdfs:label \"q-a\" }", context="",
                              cut_prefix=True).answer
    assert answer == [a.id]
    full = client.query_srv(query_string="SELECT ?x ?c WHERE { ?x a ?c . ?x rdfs:label \"q-a\" . "
                                         "FILTER(?c != owl:NamedIndividual) }", context="scene",
                            cut_prefix=False).answer
    assert full == [f"<http://rvmi.aau.dk/ontologies/skiros.owl#{a.id.split(':')[1]}> "
                    "<http://rvmi.aau.dk/ontologies/skiros.owl#Product> "]
    classes = client.query_srv(query_string="SELECT ?c WHERE { ?c rdfs:subClassOf skiros:Manipulatable }",
                               context="", cut_prefix=True).answer
    assert "skiros:Product" in classes


def test_ontology_modify(client):
    import skiros2_msgs.msg as msgs

    def st(s, p, o, value=True):
        return msgs.Statement(relation=msgs.Relation(subjectId=s, predicate=p, objectId=o), value=value)

    assert client.onto_modify_srv(author="test", context="learned", statements=[
        st("skiros:Gadget", "rdf:type", "owl:Class"), st("skiros:Gadget", "rdfs:subClassOf", "skiros:Product")]).ok
    gadget = client.add(product("gadget", etype="skiros:Gadget"))
    assert gadget.id.startswith("skiros:Gadget-")
    answer = client.query_srv(query_string="SELECT ?c WHERE { ?c rdfs:subClassOf skiros:Product }", context="learned",
                              cut_prefix=True).answer
    assert answer == ["skiros:Gadget"]


def test_lock(client):
    assert client.lock_srv(data=True).success
    assert client.lock_srv(data=False).success
    response = client.lock_srv(data=False)
    assert not response.success and response.message == "Mutex already unlocked."


# --- bad input ------------------------------------------------------------------------------------------------------

def _error(call):
    import rospy

    with pytest.raises(rospy.ServiceException) as info:
        call()
    return str(info.value)


def test_bad_input_is_refused_with_a_reason(client, server):
    import skiros2_msgs.msg as msgs
    from skiros2_common.core.world_element import Element
    from skiros2_common.ros.utils import element2msg

    client.add(product("bad-input-anchor"))
    before = client.scene()
    unknown_id = Element("skiros:Product", "x", "skiros:Product-9999")
    cases = {
        "unknown element id 'skiros:Product-9999'": [
            lambda: client.get("get", msgs.WmElement(id="skiros:Product-9999")),
            lambda: client.modify("update", [unknown_id]),
            lambda: client.modify("update_properties", [unknown_id]),
            lambda: client.modify("remove", [unknown_id]),
            lambda: client.get("get_recursive", msgs.WmElement(id="skiros:Product-9999"), "skiros:sceneProperty")],
        "unknown type 'skiros:Unicorn'": [lambda: client.add(product("u", etype="skiros:Unicorn"))],
        "unknown relation predicate 'skiros:flies'": [
            lambda: client.modify("add", [_with_relation(product("f"), "-1", "skiros:flies", "skiros:Scene-0")]),
            lambda: client.relations("skiros:Scene-0", "skiros:flies", "")],
        "relation": [lambda: client.modify("add", [_with_relation(product("g"), "-1", "skiros:contain",
                                                                  "skiros:Product-9999")])],
        "not valid JSON": [lambda: client.modify("add", [_bad_json(element2msg(product("j")))], raw=True)],
        "unknown type name": [lambda: client.modify("add", [_bad_type(element2msg(product("k")))], raw=True)],
        "SPARQL syntax error": [lambda: client.query_srv(query_string="SELEKT ?x WHERE {", context="",
                                                         cut_prefix=True)],
        "UPDATE refused": [lambda: client.query_srv(query_string="DELETE WHERE { ?s ?p ?o }", context="",
                                                    cut_prefix=True),
                           lambda: client.query_srv(query_string="INSERT DATA { skiros:a skiros:b skiros:c }",
                                                    context="", cut_prefix=True)],
        "unknown action": [lambda: client.get("fetch", msgs.WmElement(id="skiros:Scene-0"))],
        "in context 'nowhere' (the context is empty": [
            lambda: client.get("get", msgs.WmElement(id="skiros:Scene-0"), context="nowhere")],
    }
    for expected, calls in cases.items():
        for call in calls:
            message = _error(call)
            assert expected in message, message
            assert client.scene() == before
    # bool services answer False and log the reason
    assert not client.set_relation("skiros:Scene-0", "skiros:contain", "skiros:Product-9999")
    assert not client.set_relation("skiros:Scene-0", "skiros:flies", "skiros:Scene-0")
    for filename in ("../escape.turtle", "/etc/passwd", "sub/../../escape.turtle", "/tmp/elsewhere.turtle"):
        assert not client.load_and_save_srv(action="save", filename=filename, context="scene").ok
        assert not client.load_and_save_srv(action="load", filename=filename, context="scene").ok
    assert not client.load_and_save_srv(action="load", filename="bad.turtle", context="scene").ok
    assert not client.load_and_save_srv(action="load", filename="missing.turtle", context="scene").ok
    assert not client.onto_modify_srv(author="t", context="", statements=[msgs.Statement(
        relation=msgs.Relation(subjectId="nope:X", predicate="rdf:type", objectId="owl:Class"), value=True)]).ok
    assert not client.onto_modify_srv(author="t", context="scene", statements=[msgs.Statement(
        relation=msgs.Relation(subjectId="skiros:X", predicate="rdf:type", objectId="owl:Class"), value=True)]).ok
    assert client.scene() == before
    assert not os.path.exists("/tmp/elsewhere.turtle")
    out = wait_for(lambda: "Turtle syntax error at line 6" in server.output() and server.output())
    assert "bad.turtle" in out and "outside the workspace" in out
    assert server.alive()


def _with_relation(e, s, p, o):
    e.addRelation(s, p, o)
    return e


def _bad_json(m):
    m.properties[0].dataValue = "[1.5, oops"
    return m


def _bad_type(m):
    m.properties[0].dataType = "no.such.Type"
    return m


# --- concurrency ------------------------------------------------------------------------------------------------------

def test_concurrent_clients(client):
    from skiros2_common.core.world_element import Element

    kept, errors = [[] for _ in range(4)], []

    def work(n):
        try:
            mine = Client()
            for i in range(40):
                e = mine.add(product(f"conc-{n}-{i}"))
                e.setProperty("skiros:Weight", float(i))
                mine.modify("update", [e])
                if i % 4 == 3:
                    mine.modify("remove", [Element("skiros:Product", "", e.id)])
                else:
                    kept[n].append(e.id)
        except Exception as ex:  # noqa: BLE001 - reported below
            errors.append(ex)

    threads = [threading.Thread(target=work, args=(n,)) for n in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert not errors, errors
    all_ids = [i for ids in kept for i in ids]
    assert len(all_ids) == len(set(all_ids)) == 120
    scene = client.scene()
    for n, ids in enumerate(kept):
        for i in ids:
            assert scene[i][1].startswith(f"conc-{n}-")
    labels = [v[1] for v in scene.values() if v[1].startswith("conc-")]
    assert len(labels) == 120


# --- durability: SIGKILL and respawn -------------------------------------------------------------------------------

def _node_pid(name):
    import rosgraph

    try:
        uri = rosgraph.Master("/wm_test").lookupNode(name)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/wm_test")
    except (rosgraph.MasterError, OSError, xmlrpc.client.Error):
        return None  # not registered (yet), or gone
    return pid if code == 1 else None


def test_sigkill_and_respawn_keep_acknowledged_changes(ros_node, start_node, tmp_path):
    import rospy

    import skiros2_msgs.msg as msgs
    from skiros2_common.core.world_element import Element

    _forget_params("/respawn")
    launch = tmp_path / "respawn.launch"
    launch.write_text(WRAPPER_LAUNCH.format(workspace=tmp_path))
    proc = start_node(["roslaunch", "--wait", str(launch)], "roslaunch-respawn")
    rospy.wait_for_service("/respawn/wm/get", timeout=60.0)
    c = Client("/respawn/wm")
    ids = [c.add(product(f"durable-{i}")).id for i in range(20)]
    e = c.element(ids[0])
    e.setProperty("skiros:Weight", [9.0, 10.0])
    c.modify("update", [e])
    assert c.set_relation(ids[1], "skiros:hasA", ids[2])
    c.modify("remove", [Element("skiros:Product", "", ids[3])])
    before = c.scene()
    pid = _node_pid("/respawn/wm")
    assert pid
    os.kill(pid, signal.SIGKILL)
    new_pid = wait_for(lambda: (p := _node_pid("/respawn/wm")) and p != pid and p, timeout=60.0)
    assert new_pid, proc.output()
    rospy.wait_for_service("/respawn/wm/get", timeout=30.0)

    def answered():
        try:
            return Client("/respawn/wm").scene()
        except (rospy.ServiceException, OSError):
            return None

    after = wait_for(answered, timeout=30.0)
    assert after == before
    assert "resumed from the journal" in proc.output()
    # the respawned server goes on handing out fresh ids, and the journal records again
    c = Client("/respawn/wm")
    assert c.element(ids[0]).getProperty("skiros:Weight").values == [9.0, 10.0]
    assert c.add(product("after-respawn")).id not in before
    assert ids[3] not in after and len(c.get("get", msgs.WmElement(id=ids[4])).elements) == 1


def test_a_new_run_starts_afresh_unless_persistent(ros_node, workspace, tmp_path):
    """A clean stop (SIGINT) ends the run: the next start loads ~init_scene; ~persistent resumes anyway."""
    import rospy

    from skiros2_common.testing import NodeProcess

    def run(persistent, add=None):
        _forget_params("/fresh")
        proc = NodeProcess(["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                            "__ns:=/fresh", f"_workspace_dir:={workspace}", f"_journal_dir:={tmp_path}",
                            "_init_scene:=init.turtle", f"_persistent:={str(persistent).lower()}"],
                           dict(ros_node.env), str(tmp_path / "fresh.log")).start()
        try:
            rospy.wait_for_service("/fresh/wm/get", timeout=30.0)
            c = Client("/fresh/wm")
            labels = sorted(v[1] for v in c.scene().values())
            if add:
                c.add(product(add))
            return labels
        finally:
            proc.stop()
            _forget_params("/fresh")

    assert run(False, add="gone") == ["init", "init-box"]
    assert run(False) == ["init", "init-box"]  # the addition did not survive the end of the run
    assert run(True, add="kept") == ["init", "init-box"]
    assert run(True) == ["init", "init-box", "kept"]
