"""No request freezes the world model server (issue 8, class 4) and no query reaches outside it (class 5): through
a real server, a SPARQL query past its budget is stopped while other clients' changes are answered, SERVICE is
refused without a connection being made, and the advisory lock has an owner and frees itself when its owner dies.
"""

import socket
import subprocess
import threading

import pytest


def _item(label):
    from skiros2_common.core.world_element import Element

    return Element("skiros:Product", label)


def test_a_runaway_query_is_stopped_and_other_clients_are_served(servers):
    import rospy

    import skiros2_msgs.srv as srvs

    server = servers("wm_budget", extra=["_query_timeout:=1.0"]).start()
    wmi = server.interface()
    query = rospy.ServiceProxy("/wm/ontology/query", srvs.WoQuery)
    answers = []

    def runaway():
        try:
            query(query_string='SELECT ?a WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i FILTER(STR(?c) = "none") }',
                  context="", cut_prefix=True)
            answers.append("answered")
        except rospy.ServiceException as e:
            answers.append(str(e))

    thread = threading.Thread(target=runaway)
    thread.start()
    added = [wmi.add_element(_item(f"while querying {i}")) for i in range(5)]  # answered meanwhile
    thread.join(30)
    assert len(answers) == 1 and "budget of 1 s" in answers[0], answers
    assert all(wmi.get_element(e.id).label == e.label for e in added)


def test_service_clauses_never_connect_anywhere(servers):
    server = servers("wm_service").start()
    wmi = server.interface()
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)
    listener.settimeout(0.5)
    port = listener.getsockname()[1]
    try:
        for q in (f"SELECT * WHERE {{ SERVICE <http://127.0.0.1:{port}/> {{ ?s ?p ?o }} }}",
                  f"SELECT ?o FROM <http://127.0.0.1:{port}/data.ttl> WHERE {{ ?s ?p ?o }}",
                  "SELECT ?o FROM <file:///etc/hostname> WHERE { ?s ?p ?o }"):
            with pytest.raises(Exception, match="SERVICE|FROM"):
                wmi.query_ontology(q)
        with pytest.raises(socket.timeout):
            listener.accept()
    finally:
        listener.close()


def _cli_lock(env, value):
    """``rosservice call /wm/lock`` from a short-lived node of its own (it exits right after the answer)."""
    run = subprocess.run(["rosservice", "call", "/wm/lock", f"data: {value}"], capture_output=True, text=True,
                         timeout=60, env=env)
    assert run.returncode == 0, run.stdout + run.stderr
    return run.stdout


def test_the_lock_has_an_owner_a_lease_and_frees_itself_when_its_owner_dies(servers, ros_node):
    import rospy
    from std_srvs.srv import SetBool

    servers("wm_lock", extra=["_lock_wait:=3.0", "_lock_lease:=30.0"]).start()
    lock = rospy.ServiceProxy("/wm/lock", SetBool)
    assert lock(True).success
    assert lock(True).message == "lease renewed"  # taking it twice does not deadlock
    out = _cli_lock(ros_node.env, "false")  # another node cannot release it
    assert "success: False" in out and "only its owner" in out
    out = _cli_lock(ros_node.env, "true")  # nor take it: it waits (bounded), then says who holds it
    assert "success: False" in out and "locked by /skiros2_tests" in out
    assert lock(False).success
    out = _cli_lock(ros_node.env, "true")  # this owner exits at once, holding the lock...
    assert "success: True" in out
    answer = lock(True)  # ...and the lock is free again without anyone releasing it
    assert answer.success, answer.message
    assert lock(False).success
    assert lock(False).message == "Mutex already unlocked."
