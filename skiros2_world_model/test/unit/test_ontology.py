"""Unit tests of skiros2_world_model.core.ontology on the project's own ontology (plain Python, no ROS master)."""

import threading
from pathlib import Path

import owlrl
import pytest
from rdflib import OWL, RDF, RDFS, Dataset, Graph, Literal, URIRef

from skiros2_world_model.core.ontology import Ontology, OntologyError

REPO_ROOT = Path(__file__).resolve().parents[3]
OWL_DIR = REPO_ROOT / "skiros2" / "skiros2" / "owl"
SKIROS = "http://rvmi.aau.dk/ontologies/skiros.owl#"
IEEE = "http://www.inf.ufrgs.br/phi-group/ontologies/"
BUILTIN = (str(RDF), str(RDFS), str(OWL), "http://www.w3.org/2001/XMLSchema#")


@pytest.fixture(scope="module")
def onto():
    ontology = Ontology()
    ontology.load_directory(OWL_DIR)
    ontology.warm_up()
    return ontology


@pytest.fixture
def fresh():
    """An ontology of its own, for tests that change it."""
    ontology = Ontology()
    ontology.load_directory(OWL_DIR)
    return ontology


def owlrl_supers(graph):
    """{term: its named super classes / super properties} entailed by owlrl's OWL-RL closure of the TBox."""
    individuals = set(graph.subjects(RDF.type, OWL.NamedIndividual))
    tbox = Graph()
    for triple in graph.triples((None, None, None)):
        if triple[0] not in individuals:
            tbox.add(triple)
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(tbox)

    def named(term):
        return isinstance(term, URIRef) and not str(term).startswith(BUILTIN)

    def supers(types, predicate):
        terms = {s for t in types for s in tbox.subjects(RDF.type, t) if named(s)}
        return {s: {s} | {o for o in tbox.objects(s, predicate) if named(o)} for s in terms}

    return (supers([OWL.Class], RDFS.subClassOf),
            supers([OWL.ObjectProperty, OWL.DatatypeProperty], RDFS.subPropertyOf))


def assert_same_as_owlrl(ontology):
    classes, props = owlrl_supers(ontology.graph)
    light = ontology.uri2lightstring
    assert len(classes) > 20 and len(props) > 20
    for cls, expected in classes.items():
        assert set(ontology.super_classes(cls)) == {light(c) for c in expected}, light(cls)
    for prop, expected in props.items():
        assert set(ontology.super_properties(prop)) == {light(p) for p in expected}, light(prop)


# --- loading ---------------------------------------------------------------------------------------------------

def test_one_context_per_file_and_prefixes_bound(onto):
    assert isinstance(onto.graph, Dataset)
    assert onto.contexts() == ["cora", "corax", "rparts", "skiros", "skiros2_extensions", "skirosextra", "sumo"]
    namespaces = onto.namespaces()
    assert namespaces["skiros"] == SKIROS
    assert namespaces["sumo"] == IEEE + "sumo.owl#"
    assert namespaces["cora"] == IEEE + "cora.owl#"
    assert namespaces["corax"] == namespaces["coraX"] == IEEE + "coraX.owl#"
    assert namespaces["rparts"] == IEEE + "RParts.owl#"
    assert not [p for p in namespaces if p.startswith(("ns", "default"))]
    assert isinstance(onto.lock, type(threading.RLock()))


def test_ontology_declarations_and_import_chain(onto):
    imports = {str(s): {str(o) for o in onto.graph.objects(s, OWL.imports)}
               for s in onto.graph.subjects(RDF.type, OWL.Ontology)}
    assert imports == {
        IEEE + "sumo.owl": set(),
        IEEE + "coraX.owl": {IEEE + "sumo.owl"},
        IEEE + "cora.owl": {IEEE + "coraX.owl"},
        IEEE + "RParts.owl": {IEEE + "cora.owl"},
        "http://rvmi.aau.dk/ontologies/skiros.owl": {IEEE + "RParts.owl"},
        "http://rvmi.aau.dk/ontologies/skirosExtra.owl": {"http://rvmi.aau.dk/ontologies/skiros.owl"},
        "http://rvmi.aau.dk/ontologies/skiros2_extensions.owl": {"http://rvmi.aau.dk/ontologies/skiros.owl"},
    }


def test_turtle_syntax_error_names_file_and_line_and_leaves_store_unchanged(fresh, tmp_path):
    broken = tmp_path / "broken.ttl"
    broken.write_text('@prefix ex: <http://example.org/ex#> .\nex:a a ex:B .\nex:c ex:d "unterminated .\n')
    before, contexts = len(fresh.graph), fresh.contexts()
    with pytest.raises(OntologyError) as error:
        fresh.load_file(broken)
    assert str(broken) in str(error.value) and "line 3" in str(error.value) and "Turtle" in str(error.value)
    assert len(fresh.graph) == before and fresh.contexts() == contexts
    assert "ex" not in fresh.namespaces()


def test_owl_file_that_is_neither_rdfxml_nor_turtle(fresh, tmp_path):
    broken = tmp_path / "broken.owl"
    broken.write_text('<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">\n'
                      '  <rdf:Description rdf:about="http://example.org/a">\n</rdf:RDF>\n')
    before = len(fresh.graph)
    with pytest.raises(OntologyError, match=r"broken\.owl: not valid RDF/XML \(line 4.*not valid Turtle"):
        fresh.load_file(broken)
    assert len(fresh.graph) == before


def test_owl_file_in_turtle_and_bad_paths(fresh, tmp_path):
    (tmp_path / "extra.owl").write_text("@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
                                        "<http://example.org/Extra.owl> a owl:Ontology .\n"
                                        "<http://example.org/Extra.owl#Gadget> a owl:Class .\n")
    assert fresh.load_file(tmp_path / "extra.owl", context_id="mine") == "mine"
    assert fresh.uri2lightstring(URIRef("http://example.org/Extra.owl#Gadget")) == "extra:Gadget"
    with pytest.raises(OntologyError, match="no such file"):
        fresh.load_file(tmp_path / "missing.ttl")
    with pytest.raises(OntologyError, match="not an ontology file"):
        fresh.load_file(tmp_path / "notes.txt")
    with pytest.raises(OntologyError, match="no such directory"):
        fresh.load_directory(tmp_path / "nowhere")


def test_load_directory_is_recursive_sorted_and_skips_scenes(tmp_path):
    ttl = "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n<http://example.org/{0}> a owl:Ontology .\n"
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "Beta.ttl").write_text(ttl.format("beta"))
    (tmp_path / "alpha.owl").write_text(
        '<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
        'xmlns:owl="http://www.w3.org/2002/07/owl#">\n'
        '  <owl:Ontology rdf:about="http://example.org/alpha.owl"/>\n</rdf:RDF>\n')
    (tmp_path / "scene.turtle").write_text(ttl.format("scene"))
    ontology = Ontology()
    assert ontology.load_directory(tmp_path) == ["alpha", "beta"]
    assert "scene" not in ontology.contexts()
    assert set(ontology.namespaces()) >= {"alpha", "beta"}


# --- names ------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["skiros:Scene", "sumo:Agent", "cora:Robot", "corax:PhysicalEnvironment",
                                  "rparts:GripperEffector", "skiros:test_robot", "rdfs:subClassOf"])
def test_lightstring_round_trip(onto, name):
    uri = onto.lightstring2uri(name)
    assert isinstance(uri, URIRef)
    assert onto.uri2lightstring(uri) == name
    assert onto.lightstring2uri(str(uri)) == uri == onto.lightstring2uri(f"<{uri}>") == onto.lightstring2uri(uri)


def test_lightstring_defaults_aliases_and_errors(onto):
    assert onto.lightstring2uri(":Scene") == onto.lightstring2uri("Scene") == URIRef(SKIROS + "Scene")
    assert onto.lightstring2uri("coraX:PhysicalEnvironment") == onto.lightstring2uri("corax:PhysicalEnvironment")
    assert onto.uri2lightstring(URIRef(IEEE + "coraX.owl#PhysicalEnvironment")) == "corax:PhysicalEnvironment"
    assert onto.uri2lightstring(URIRef("http://example.org/x#y")) == "http://example.org/x#y"
    assert onto.uri2lightstring(Literal(3.0)) == "3.0"
    assert onto.uri2lightstring(Literal("map")) == "map"
    assert onto.uri2lightstring(Literal(True)) == "True"
    for bad in ("nope:Thing", "", "   ", None):
        with pytest.raises(OntologyError):
            onto.lightstring2uri(bad)
    assert "no_default" not in Ontology(default_prefix="no_default").namespaces()
    with pytest.raises(OntologyError, match="default prefix 'no_default'"):
        Ontology(default_prefix="no_default").lightstring2uri("Scene")


# --- hierarchy --------------------------------------------------------------------------------------------------

def test_class_hierarchy(onto):
    assert onto.is_subclass("cora:Robot", "sumo:Agent") and onto.is_subclass("cora:Robot", "sumo:Device")
    assert "cora:Robot" in onto.sub_classes("sumo:Agent")
    assert set(onto.super_classes("cora:Robot")) == {
        "cora:Robot", "sumo:Agent", "sumo:Device", "sumo:Artifact", "sumo:Object", "sumo:Physical", "sumo:Entity"}
    assert onto.is_subclass("rparts:GripperEffector", "sumo:Device")
    assert onto.super_classes("rparts:GripperEffector")[:2] == ["rparts:GripperEffector", "rparts:EndEffector"]
    assert onto.is_subclass("rparts:ArmDevice", "sumo:Device") and onto.is_subclass("skiros:DepthCamera", "rparts:Sensor")
    assert onto.is_subclass("sumo:Group", "sumo:Agent")  # through owl:intersectionOf
    assert not onto.is_subclass("sumo:Agent", "cora:Robot")
    assert set(onto.sub_classes("skiros:Skill")) == {"skiros:Skill", "skiros:CompoundSkill", "skiros:PrimitiveSkill"}
    assert set(onto.sub_classes("skiros:Location")) == {
        "skiros:Location", "skiros:Container", "skiros:LargeBox", "skiros:TransformationPose", "skiros:GraspingPose",
        "skiros:ApproachPose", "skiros:PlacingPose", "skiros:ObservationPose"}
    assert set(onto.sub_classes("skiros:Manipulatable")) == {
        "skiros:Manipulatable", "skiros:Part", "skiros:Product", "skiros:Starter"}


def test_equivalent_classes_count(onto):
    assert {"corax:PhysicalEnvironment", "cora:RoboticEnvironment"} <= set(onto.sub_classes("skiros:Scene"))
    assert "skiros:Scene" in onto.sub_classes("corax:PhysicalEnvironment")
    assert "skiros:Scene" in onto.super_classes("corax:PhysicalEnvironment")
    assert onto.is_subclass("skiros:Scene", "corax:PhysicalEnvironment")
    assert onto.is_subclass("corax:PhysicalEnvironment", "skiros:Scene")


def test_property_hierarchy(onto):
    for prop in ("skiros:contain", "skiros:hasA"):
        assert {"skiros:spatiallyRelated", "skiros:sceneProperty"} <= set(onto.super_properties(prop))
    assert set(onto.sub_properties("skiros:sceneProperty")) == {
        "skiros:sceneProperty", "skiros:spatiallyRelated", "skiros:contain", "skiros:hasA", "skiros:skillProperty",
        "skiros:hasParam", "skiros:hasPreCondition", "skiros:hasHoldCondition", "skiros:hasPostCondition",
        "skiros:hasCondition", "skiros:robotProperty", "skiros:hasSkill", "skiros:hasStartLocation"}
    assert set(onto.sub_properties("skiros:conditionProperty")) == {
        "skiros:conditionProperty", "skiros:at", "skiros:hasTemplate", "skiros:hasFov", "skiros:partReference"}
    assert onto.sub_properties("skiros:hasValue") == ["skiros:hasValue"]  # not part of the scene tree
    assert "skiros:PositionX" in onto.sub_properties("skiros:PhysicalObjectProperty")
    assert set(onto.sub_properties("skiros:Size")) == {"skiros:Size", "skiros:SizeX", "skiros:SizeY", "skiros:SizeZ"}
    assert "cora:robotPart" in onto.sub_properties("sumo:part")


def test_answers_put_the_argument_first_and_direct_answers(onto):
    assert onto.sub_classes(":Skill")[0] == "skiros:Skill"
    assert onto.sub_classes("skiros:Unknown") == ["skiros:Unknown"]
    assert onto.super_properties("skiros:unknownProperty") == ["skiros:unknownProperty"]
    direct = onto.sub_classes("sumo:Device", recursive=False)
    assert direct[0] == "sumo:Device" and "rparts:EndEffector" in direct and "rparts:GripperEffector" not in direct
    assert set(onto.super_classes("sumo:Group", recursive=False)) == {"sumo:Group", "sumo:Agent", "sumo:Collection"}
    assert onto.sub_properties("skiros:sceneProperty", recursive=False) == [
        "skiros:sceneProperty", "skiros:robotProperty", "skiros:skillProperty", "skiros:spatiallyRelated"]


def test_rules_answer_the_same_as_an_owlrl_closure(onto):
    assert_same_as_owlrl(onto)


def test_rules_match_owlrl_on_defined_classes(tmp_path):
    """Intersections, unions, equivalences and restrictions (scm-int/uni/eqc/svf/avf/hv/eqp), checked against owlrl."""
    (tmp_path / "defined.ttl").write_text("""
@prefix owl: <http://www.w3.org/2002/07/owl#> . @prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix : <http://example.org/defined.owl#> .
<http://example.org/defined.owl> a owl:Ontology .
:A a owl:Class . :B a owl:Class . :C a owl:Class ; rdfs:subClassOf :B . :D a owl:Class . :E a owl:Class .
:F a owl:Class . :G a owl:Class . :H a owl:Class . :I a owl:Class . :J a owl:Class . :K a owl:Class .
:p a owl:ObjectProperty . :q a owl:ObjectProperty ; rdfs:subPropertyOf :p . :r a owl:ObjectProperty ;
    owl:equivalentProperty :q . :v a owl:NamedIndividual .
:AB a owl:Class ; owl:equivalentClass [ owl:intersectionOf ( :A :B ) ] .
:AorB a owl:Class ; owl:equivalentClass [ owl:unionOf ( :A :B ) ] .
:D rdfs:subClassOf [ a owl:Restriction ; owl:onProperty :p ; owl:someValuesFrom :C ] .
:SomePB a owl:Class ; owl:equivalentClass [ a owl:Restriction ; owl:onProperty :p ; owl:someValuesFrom :B ] .
:E rdfs:subClassOf [ a owl:Restriction ; owl:onProperty :q ; owl:someValuesFrom :B ] .
:F rdfs:subClassOf [ a owl:Restriction ; owl:onProperty :p ; owl:allValuesFrom :C ] .
:AllPB a owl:Class ; owl:equivalentClass [ a owl:Restriction ; owl:onProperty :p ; owl:allValuesFrom :B ] .
:G rdfs:subClassOf [ a owl:Restriction ; owl:onProperty :p ; owl:allValuesFrom :K ] .
:AllQK a owl:Class ; owl:equivalentClass [ a owl:Restriction ; owl:onProperty :q ; owl:allValuesFrom :K ] .
:H rdfs:subClassOf [ a owl:Restriction ; owl:onProperty :r ; owl:hasValue :v ] .
:ValPV a owl:Class ; owl:equivalentClass [ a owl:Restriction ; owl:onProperty :p ; owl:hasValue :v ] .
:I owl:equivalentClass :J .
""")
    ontology = Ontology(default_prefix="defined")
    ontology.load_directory(tmp_path)
    for sub, sup in [("AB", "A"), ("AB", "B"), ("A", "AorB"), ("C", "AorB"), ("D", "SomePB"), ("E", "SomePB"),
                     ("F", "AllPB"), ("G", "AllQK"), ("H", "ValPV"), ("I", "J"), ("J", "I")]:
        assert ontology.is_subclass(sub, sup), (sub, sup)
    assert set(ontology.super_properties("r")) == {"defined:r", "defined:q", "defined:p"}
    assert not ontology.is_subclass("A", "AB")
    classes, props = owlrl_supers(ontology.graph)
    for cls, expected in classes.items():
        assert set(ontology.super_classes(cls)) == {ontology.uri2lightstring(c) for c in expected}, cls
    for prop, expected in props.items():
        assert set(ontology.super_properties(prop)) == {ontology.uri2lightstring(p) for p in expected}, prop


def test_changes_refresh_the_hierarchy_lazily(fresh, monkeypatch):
    fresh.sub_classes("skiros:Skill")
    calls = []
    original = fresh.refresh_hierarchy
    monkeypatch.setattr(fresh, "refresh_hierarchy", lambda: (calls.append(1), original())[1])
    # scene-like individuals do not touch the hierarchy
    fresh.add_triples([("skiros:Starter-7", RDF.type, "skiros:Starter"),
                       ("skiros:Starter-7", "skiros:Weight", Literal(2.5))], context="scene")
    assert fresh.individuals("skiros:Product") == ["skiros:Starter-7", "skiros:starter"]
    assert calls == []
    # a class chain as the skill manager adds it, one class at a time, queried in between
    fresh.add_triples([("skiros:Skiros2StdSkills", RDF.type, OWL.Class),
                       ("skiros:Skiros2StdSkills", RDFS.subClassOf, "skiros:Skill")])
    assert "skiros:Skiros2StdSkills" in fresh.sub_classes("skiros:Skill")
    fresh.add_triples([("skiros:Wait", RDFS.subClassOf, "skiros:Skiros2StdSkills")], context="skills")
    assert fresh.super_classes("skiros:Wait") == ["skiros:Wait", "skiros:Skill", "skiros:Skiros2StdSkills",
                                                  "sumo:Abstract", "sumo:Entity"]
    assert len(calls) == 2
    fresh.remove_triples([("skiros:Wait", None, None)])
    assert "skiros:Wait" not in fresh.sub_classes("skiros:Skill")
    assert "skiros:Starter-7" in fresh.individuals("skiros:Starter")
    fresh.remove_triples([("skiros:Starter-7", None, None)], context="scene")
    assert fresh.individuals("skiros:Starter") == ["skiros:starter"]


def test_refresh_runs_no_owlrl_closure(fresh, monkeypatch):
    """The hierarchy comes from the store's own rules (its cost: bench/bench_ontology.py), never from owlrl."""
    def no_closure(*_args, **_kwargs):
        raise AssertionError("owlrl closure computed")

    monkeypatch.setattr(owlrl.DeductiveClosure, "expand", no_closure)
    fresh.add_triples([("skiros:BenchLikeSkill", RDFS.subClassOf, "skiros:Skill")], context="skills")
    fresh.refresh_hierarchy()
    assert "skiros:BenchLikeSkill" in fresh.sub_classes("skiros:Skill")


# --- properties and individuals ---------------------------------------------------------------------------------

def test_datatypes_and_property_kinds(onto):
    for prop in ("PositionX", "PositionY", "PositionZ", "OrientationX", "OrientationY", "OrientationZ",
                 "OrientationW", "VelocityX", "ForceZ", "Weight"):
        assert onto.datatype(f"skiros:{prop}") == "xsd:float"
    assert onto.datatype("skiros:PublishTf") == "xsd:boolean"
    assert onto.datatype("skiros:FrameId") is None and onto.datatype("skiros:hasA") is None
    assert onto.is_datatype_property("skiros:FrameId") and onto.is_datatype_property("skiros:Velocity")
    assert not onto.is_datatype_property("skiros:hasA")
    assert onto.is_object_property("skiros:hasA") and onto.is_object_property("sumo:isLocationOf")
    assert not onto.is_object_property("skiros:FrameId") and not onto.is_object_property("skiros:nothing")
    datatype_props = {onto.uri2lightstring(p) for p in onto.graph.subjects(RDF.type, OWL.DatatypeProperty)}
    # the original's 69, skiros:Velocity and skiros:RobotProperty, and skiros:AvailableForPlanning (extensions)
    assert len(datatype_props) == 72


def values(onto, individual):
    """{predicate: set of values} of an individual, as lightstrings."""
    result = {}
    for p, o in onto.graph.predicate_objects(onto.lightstring2uri(individual)):
        result.setdefault(onto.uri2lightstring(p), set()).add(onto.uri2lightstring(o))
    return result


IDENTITY_POSE = {"skiros:PositionX": {"0.0"}, "skiros:PositionY": {"0.0"}, "skiros:PositionZ": {"0.0"},
                 "skiros:OrientationX": {"0.0"}, "skiros:OrientationY": {"0.0"}, "skiros:OrientationZ": {"0.0"},
                 "skiros:OrientationW": {"1.0"}}


def test_template_individuals(onto):
    templates = {"blank_scene", "test_robot", "test_arm", "test_gripper", "test_camera", "unknown_location",
                 "starter", "large_box_test_starter", "transformation_pose_t", "transformation_pose_linked_t"}
    assert set(onto.individuals("owl:NamedIndividual")) == {f"skiros:{t}" for t in templates}
    for template in templates:
        assert values(onto, f"skiros:{template}")["skiros:DiscreteReasoner"] == {"AauSpatialReasoner"}
    assert values(onto, "skiros:test_robot") == {
        "rdf:type": {"owl:NamedIndividual", "cora:Robot"}, "skiros:DiscreteReasoner": {"AauSpatialReasoner"},
        "skiros:SkillMgr": {"/test_robot"}, "skiros:hasStartLocation": {"skiros:unknown_location"},
        "skiros:hasA": {"skiros:test_arm"}, **IDENTITY_POSE}
    assert values(onto, "skiros:blank_scene") == {
        "rdf:type": {"owl:NamedIndividual", "skiros:Scene"}, "skiros:DiscreteReasoner": {"AauSpatialReasoner"},
        "skiros:FrameId": {"map"}, **IDENTITY_POSE}
    assert values(onto, "skiros:test_arm")["skiros:hasA"] == {"skiros:test_gripper", "skiros:test_camera"}
    assert values(onto, "skiros:test_gripper")["skiros:ContainerState"] == {"Empty"}
    assert values(onto, "skiros:test_camera")["skiros:StateProperty"] == {"Idle"}
    assert values(onto, "skiros:test_camera")["skiros:LinkedToFrameId"] == {""}
    assert values(onto, "skiros:starter")["skiros:Weight"] == {"3.0"}
    assert values(onto, "skiros:large_box_test_starter")["skiros:partReference"] == {"skiros:starter"}
    assert values(onto, "skiros:transformation_pose_linked_t")["skiros:LinkedToFrameId"] == {""}
    assert onto.types("skiros:test_arm") == ["rparts:ArmDevice"]
    assert onto.types("skiros:transformation_pose_t") == ["skiros:TransformationPose"]
    assert onto.individuals("sumo:Device") == [
        "skiros:test_arm", "skiros:test_camera", "skiros:test_gripper", "skiros:test_robot"]
    assert onto.individuals("skiros:Scene") == ["skiros:blank_scene"]
    assert onto.individuals("skiros:Location", recursive=False) == ["skiros:unknown_location"]


# --- SPARQL -----------------------------------------------------------------------------------------------------

def test_query_rows(onto):
    assert onto.query("SELECT ?x WHERE { ?x a skiros:Starter }") == ["skiros:starter"]
    assert onto.query("SELECT ?x ?f WHERE { ?x skiros:FrameId ?f }") == ["skiros:blank_scene map "]
    assert onto.query("SELECT ?x ?f WHERE { ?x skiros:FrameId ?f }", cut_prefix=False) == [
        f'<{SKIROS}blank_scene> "map" ']
    assert onto.query("SELECT ?w WHERE { skiros:starter skiros:Weight ?w }", cut_prefix=False) == [
        '"3.0"^^<http://www.w3.org/2001/XMLSchema#double>']
    assert onto.query("SELECT ?x ?y WHERE { ?x a skiros:Starter OPTIONAL { ?x skiros:FrameId ?y } }") == [
        "skiros:starter  "]
    assert onto.query("ASK { skiros:test_robot a cora:Robot }") == ["True"]
    assert onto.query("ASK { skiros:test_robot a skiros:Scene }") == ["False"]
    assert onto.query("CONSTRUCT { ?x a skiros:Thing } WHERE { ?x a skiros:Starter }") == [
        "skiros:starter rdf:type skiros:Thing "]
    assert sorted(onto.query("SELECT ?c WHERE { ?c rdfs:subClassOf skiros:Manipulatable }")) == [
        "skiros:Part", "skiros:Product"]


def test_query_contexts(onto):
    robots = "SELECT ?x WHERE { ?x a cora:Robot }"
    assert onto.query(robots) == onto.query(robots, context="skirosextra") == ["skiros:test_robot"]
    assert onto.query(robots, context="skiros") == []
    assert onto.query(robots, context="no_such_context") == []
    assert "no_such_context" not in onto.contexts()


def test_update_is_refused_and_changes_nothing(fresh):
    before = len(fresh.graph)
    for update in ("INSERT DATA { skiros:a skiros:b skiros:c }", "DELETE WHERE { ?s ?p ?o }",
                   "PREFIX ex: <http://example.org/> CLEAR ALL", "LOAD <http://example.org/x.ttl>"):
        with pytest.raises(OntologyError, match="UPDATE refused"):
            fresh.query(update)
    assert len(fresh.graph) == before


def test_bad_sparql(onto):
    with pytest.raises(OntologyError, match="syntax error"):
        onto.query("SELECT ?x WHERE { ?x a }")
    with pytest.raises(OntologyError, match="Unknown namespace prefix"):
        onto.query("SELECT ?x WHERE { ?x a nope:Thing }")


def test_concurrent_use(fresh):
    errors = []

    def work(n):
        try:
            for i in range(30):
                fresh.add_triples([(f"skiros:Part-{n}{i}", RDF.type, "skiros:Part")], context="scene")
                assert "skiros:Part" in fresh.sub_classes("skiros:Manipulatable")
                assert fresh.query("SELECT ?x WHERE { ?x a skiros:Starter }") == ["skiros:starter"]
                fresh.individuals("skiros:Part")
        except Exception as exc:  # reported below
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(n,)) for n in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert errors == []
    assert len(fresh.individuals("skiros:Part")) == 120
