"""No request freezes the world model, reaches outside the store, or grows its memory (issue 8, classes 4-6), in
the stores themselves (no ROS): SPARQL within a time and row budget, SERVICE and FROM refused, the advisory lock
with an owner and a lease, and caches that keep nothing of unknown names or of large values."""

import socket
import threading

import pytest

from skiros2_common.core.world_element import Element
from skiros2_world_model.core.advisory_lock import AdvisoryLock
from skiros2_world_model.core.ontology import OntologyError, QueryBudget
from skiros2_world_model.core.world_model import SCENE_ROOT, WorldModel, WorldModelError


@pytest.fixture(scope="module")
def onto(project_ontology):
    o = project_ontology
    o.budget = QueryBudget(seconds=0.5, rows=500)
    return o


@pytest.fixture
def wm(onto):
    w = WorldModel(onto, "bounded")
    w.reset()
    yield w
    w._clear()


# --- SPARQL: the store only, within a budget ------------------------------------------------------------------

@pytest.fixture
def listener():
    """A TCP port that records whether anything connected to it."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(5)
    server.settimeout(0.3)
    yield server.getsockname()[1], server
    server.close()


def test_queries_never_reach_outside_the_store(onto, listener, tmp_path):
    port, server = listener
    secret = tmp_path / "secret.ttl"
    secret.write_text("<http://example.org/secret> <http://example.org/is> \"leaked\" .\n")
    url = f"http://127.0.0.1:{port}/sparql"
    queries = [
        f"SELECT * WHERE {{ SERVICE <{url}> {{ ?s ?p ?o }} }}",
        f"SELECT * WHERE {{ SERVICE SILENT <{url}> {{ ?s ?p ?o }} }}",
        f"SELECT ?c WHERE {{ ?c a owl:Class OPTIONAL {{ SERVICE <{url}> {{ ?c ?p ?o }} }} }}",
        f"SELECT * WHERE {{ {{ SELECT ?s WHERE {{ SERVICE <{url}> {{ ?s ?p ?o }} }} }} }}",
        f"SELECT ?o FROM <{secret.as_uri()}> WHERE {{ ?s ?p ?o }}",
        f"SELECT ?o FROM NAMED <{secret.as_uri()}> WHERE {{ GRAPH ?g {{ ?s ?p ?o }} }}",
        f"SELECT ?o FROM <{url}> WHERE {{ ?s ?p ?o }}",
        f"ASK FROM <{secret.as_uri()}> {{ ?s ?p \"leaked\" }}",
        f"CONSTRUCT {{ ?s ?p ?o }} FROM <{url}> WHERE {{ ?s ?p ?o }}",
    ]
    for query in queries:
        with pytest.raises(OntologyError, match="SERVICE|FROM"):
            onto.query(query)
    with pytest.raises(socket.timeout):
        server.accept()  # nobody connected
    assert onto.query('ASK { ?s ?p "leaked" }') == ["False"]


@pytest.mark.parametrize("query", [
    'SELECT ?a WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i FILTER(STR(?c) = "no such text") }',
    'SELECT ?a WHERE { ?a ?b ?c . ?d ?e ?f FILTER(STR(?c) = STR(?f) && STR(?c) = "nothing") }',
    'SELECT (COUNT(*) AS ?n) WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i }',
    'SELECT ?a WHERE { ?a (!rdf:nothing)* ?b . ?b ?p ?c . ?c ?q ?d FILTER(?a = "x") }',
])
def test_a_query_past_its_time_budget_is_stopped_and_the_store_is_free_again(onto, query):
    with pytest.raises(OntologyError, match="budget of 0.5 s"):
        onto.query(query)
    got = []
    thread = threading.Thread(target=lambda: got.append(onto.query("SELECT ?c WHERE { ?c a owl:Class } LIMIT 1")))
    thread.start()
    thread.join(10)
    assert got and len(got[0]) == 1  # the lock was given back


@pytest.mark.parametrize("query", ["SELECT ?s ?p ?o WHERE { ?s ?p ?o }", "SELECT ?a ?d WHERE { ?a a owl:Class . ?d a owl:Class }"])
def test_a_query_past_its_row_budget_is_refused(onto, query):
    saved, onto.budget = onto.budget, QueryBudget(seconds=60, rows=500)  # the time budget must not come first
    try:
        with pytest.raises(OntologyError, match="more than 500 rows"):
            onto.query(query)
        assert len(onto.query(query + " LIMIT 10")) == 10
    finally:
        onto.budget = saved


@pytest.mark.parametrize("query, why", [("", "empty"), ("   \n", "empty"), (None, "empty"),
                                        ("SELECT ?x WHERE { ?x ?y ?z } # " + "x" * 200_000, "characters"),
                                        ("DELETE WHERE { ?s ?p ?o }", "UPDATE refused"),
                                        ("SELEKT ?x", "syntax error")])
def test_bad_queries_say_what_is_wrong(onto, query, why):
    with pytest.raises(OntologyError, match=why):
        onto.query(query)


# --- the advisory lock ----------------------------------------------------------------------------------------

class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_the_lock_has_an_owner_and_a_lease():
    clock = Clock()
    alive = {"/a": True, "/b": True}
    lock = AdvisoryLock(lease_s=10, wait_s=0, owner_alive=lambda o: alive[o], clock=clock)
    assert lock.acquire("/a") == (True, "")
    assert lock.acquire("/a") == (True, "lease renewed")  # taking it twice renews it: no deadlock
    ok, why = lock.acquire("/b")
    assert not ok and "locked by /a" in why
    ok, why = lock.release("/b")
    assert not ok and "only its owner" in why and lock.owner == "/a"
    clock.now = 9.9
    assert lock.owner == "/a"
    clock.now = 20.0  # the lease ran out
    assert lock.owner is None and lock.acquire("/b")[0]
    alive["/b"] = False  # the owner died holding it
    assert lock.acquire("/a") == (True, "")
    assert lock.release("/a") == (True, "")
    assert lock.release("/a") == (False, "Mutex already unlocked.")


def test_waiting_for_the_lock_is_bounded_and_ends_when_it_is_released():
    lock = AdvisoryLock(lease_s=30, wait_s=5)
    lock.acquire("/holder")
    results = []
    waiter = threading.Thread(target=lambda: results.append(lock.acquire("/waiter")))
    waiter.start()
    assert lock.release("/holder")[0]
    waiter.join(5)
    assert results == [(True, "")]
    short = AdvisoryLock(lease_s=30, wait_s=0.2)
    short.acquire("/x")
    ok, why = short.acquire("/y")
    assert not ok and "try again later" in why


# --- memory: unknown names, refused and removed values leave nothing behind ------------------------------------

def _cache_sizes(w):
    o = w.ontology
    names, check, mirror = w._index.names, w._check, w._index.mirror
    return (len(names.names), len(names._uris), len(check._known_classes), len(check._known_preds), len(o._answers),
            sum(len(c) for c in mirror._literals._cache.values()))


def test_unknown_ids_types_and_predicates_are_not_remembered(wm):
    a = wm.add_element(Element("skiros:Product", "a"))
    wm.resolve_elements(Element("skiros:Product"))
    before = _cache_sizes(wm)
    attempts = (lambda i: wm.get_element(f"skiros:Product-{10_000 + i}"),
                lambda i: wm.resolve_elements(Element(f"skiros:Unicorn{i}")),
                lambda i: wm.get_recursive(SCENE_ROOT, f"skiros:noSuchRelation{i}"),
                lambda i: wm.set_relation(a.id, f"skiros:flies{i}", SCENE_ROOT))
    for i in range(500):
        for attempt in attempts:
            with pytest.raises(WorldModelError):
                attempt(i)
    assert _cache_sizes(wm) == before


def test_large_values_are_not_cached_and_removed_elements_are_released(wm):
    warm = Element("skiros:Product", "warm")  # names in use are remembered (bounded): warm them up first
    warm.setProperty("skiros:Note", "small")
    wm.remove_element(wm.add_element(warm).id)
    before = _cache_sizes(wm)
    ids = []
    for i in range(50):
        e = Element("skiros:Product", f"big{i}")
        e.setProperty("skiros:Note", f"{i}" + "x" * 100_000)
        ids.append(wm.add_element(e).id)
    for eid in ids:
        wm.remove_element(eid)
    assert _cache_sizes(wm) == before
    assert not wm.resolve_elements(Element("skiros:Product"))
