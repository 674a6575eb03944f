"""The project's ontology against the original SkiROS2's files (RDF/XML reference data in ../shared/data/upstream-owl):
the store reads the official files, and the project's own Turtle answers every hierarchy question the same way."""

import os
from pathlib import Path

import owlrl
import pytest
from rdflib import OWL, RDF, RDFS, Graph, URIRef

from skiros2_world_model.core.ontology import Ontology

REPO_ROOT = Path(__file__).resolve().parents[3]
OWL_DIR = REPO_ROOT / "skiros2" / "skiros2" / "owl"
UPSTREAM_DIR = REPO_ROOT.parent / "shared" / "data" / "upstream-owl"
SKIROS = "http://rvmi.aau.dk/ontologies/skiros.owl#"
IEEE = "http://www.inf.ufrgs.br/phi-group/ontologies/"
BUILTIN = (str(RDF), str(RDFS), str(OWL), "http://www.w3.org/2001/XMLSchema#")
TERM_TYPES = (OWL.Class, OWL.ObjectProperty, OWL.DatatypeProperty)
EXTENSIONS_CONTEXT = "skiros2_extensions"  # terms this project adds, declared in skiros2_extensions.ttl


@pytest.fixture(scope="module")
def upstream():
    if not UPSTREAM_DIR.is_dir():
        if os.environ.get("CI"):
            pytest.fail(f"the original ontology files are missing: {UPSTREAM_DIR}")
        pytest.skip(f"the original ontology files are not here: {UPSTREAM_DIR}")
    ontology = Ontology()
    assert ontology.load_directory(UPSTREAM_DIR) == ["rparts", "cora", "corax", "sumo", "skiros", "skirosextra"]
    return ontology


@pytest.fixture(scope="module")
def project():
    ontology = Ontology()
    ontology.load_directory(OWL_DIR)
    return ontology


@pytest.fixture(scope="module")
def extensions(project):
    """The terms skiros2_extensions.ttl adds: they have no counterpart in the original, so comparisons skip them."""
    terms = declared(project, [EXTENSIONS_CONTEXT])
    assert {project.uri2lightstring(t) for t in terms} == {
        "skiros:ConditionRelation", "skiros:AbstractConditionRelation", "skiros:ConditionProperty",
        "skiros:ConditionHasProperty", "skiros:ConditionIsSpecified", "skiros:ConditionGenerate",
        "skiros:ConditionOnType", "skiros:ConditionOr", "skiros:hasCondition", "skiros:AvailableForPlanning"}
    return terms


def named(term):
    return isinstance(term, URIRef) and not str(term).startswith(BUILTIN)


def declared(ontology, contexts=None, types=TERM_TYPES):
    """Named terms typed as classes or properties (in the given contexts, else anywhere)."""
    graphs = [ontology.context(c) for c in contexts] if contexts else [ontology.graph]
    return {s for g in graphs for t in types for s in g.subjects(RDF.type, t) if named(s)}


def mentioned(ontology, contexts):
    """Every named term the given contexts use, in any position."""
    return {t for c in contexts for triple in ontology.context(c) for t in triple if named(t)}


@pytest.fixture(scope="module")
def project_terms(project):
    """The classes and properties of skiros.ttl and skirosExtra.ttl, and the IEEE concepts they reference."""
    skiros_contexts = ["skiros", "skirosextra"]
    own = declared(project, skiros_contexts)
    ieee = {t for t in mentioned(project, skiros_contexts) if str(t).startswith(IEEE) and "#" in t}  # not imports
    assert ieee >= {URIRef(IEEE + n) for n in ("cora.owl#Robot", "sumo.owl#Agent", "RParts.owl#GripperEffector",
                                                 "coraX.owl#PhysicalEnvironment", "sumo.owl#isLocationOf")}
    return sorted(own | ieee)


def test_the_original_files_load(upstream):
    assert upstream.is_subclass("cora:Robot", "sumo:Agent")
    assert upstream.namespaces()["corax"] == IEEE + "coraX.owl#"
    assert upstream.uri2lightstring(URIRef(SKIROS + "hasA")) == "skiros:hasA"


def test_the_project_declares_every_skiros_term_of_the_original(upstream, project, extensions):
    original = {t for t in declared(upstream) if str(t).startswith(SKIROS)}
    assert original - declared(project) == set()
    # additions: parents the original uses without declaring them, and the skill manager's parameter value link
    additions = {t for t in declared(project) if str(t).startswith(SKIROS)} - original - extensions
    assert {project.uri2lightstring(t) for t in additions} == {"skiros:Velocity", "skiros:RobotProperty",
                                                               "skiros:hasValue"}


def test_every_ieee_term_the_project_uses_has_the_original_type(upstream, project, project_terms):
    for term in project_terms:
        if str(term).startswith(IEEE):
            assert set(upstream.graph.objects(term, RDF.type)) & set(TERM_TYPES), term
            assert set(project.graph.objects(term, RDF.type)) & set(TERM_TYPES), term


@pytest.mark.parametrize("question", ["sub_classes", "super_classes", "sub_properties", "super_properties"])
def test_hierarchy_answers_are_the_same(upstream, project, project_terms, extensions, question):
    comparable = {project.uri2lightstring(t) for t in declared(project) - extensions} | {
        project.uri2lightstring(t) for t in project_terms if t not in extensions}
    asked = 0
    for term in project_terms:
        if term in extensions and question in ("sub_classes", "super_classes"):
            continue  # skiros:ConditionProperty: the original's datatype property, punned as a condition class here
        for recursive in (True, False):
            ours = set(getattr(project, question)(term, recursive=recursive)) & comparable
            theirs = set(getattr(upstream, question)(term, recursive=recursive)) & comparable
            assert ours == theirs, (question, project.uri2lightstring(term), recursive)
            asked += 1
    assert asked > 200


def test_hierarchy_answers_for_every_ieee_term_of_the_original(upstream, project, extensions):
    comparable = {project.uri2lightstring(t) for t in declared(project) - extensions}
    for term in declared(upstream):
        if str(term).startswith(IEEE) and project.uri2lightstring(term) in comparable:
            for question in ("sub_classes", "super_classes", "sub_properties", "super_properties"):
                ours = set(getattr(project, question)(term)) & comparable
                assert ours == set(getattr(upstream, question)(term)) & comparable, (question, term)


def test_datatype_property_ranges_match(upstream, project):
    properties = declared(upstream, types=(OWL.DatatypeProperty,))
    assert len(properties) == 69
    for prop in properties:
        assert project.is_datatype_property(prop), prop
        assert project.datatype(prop) == upstream.datatype(prop), prop
    assert {upstream.uri2lightstring(p) for p in properties if upstream.datatype(p)} >= {
        "skiros:PositionX", "skiros:OrientationW", "skiros:PublishTf", "skiros:Weight", "skiros:VelocityZ"}
    for prop in declared(upstream, types=(OWL.ObjectProperty,)):
        assert project.is_object_property(prop), prop


def value_sets(ontology, individual):
    """{(predicate, value)} of an individual, literals compared by value (the original mixes plain and typed)."""
    return {(p, o.toPython() if not isinstance(o, URIRef) else o)
            for p, o in ontology.graph.predicate_objects(individual)}


def test_template_individuals_are_the_same(upstream, project):
    individuals = set(upstream.graph.subjects(RDF.type, OWL.NamedIndividual))
    assert len(individuals) == 10
    assert individuals == set(project.graph.subjects(RDF.type, OWL.NamedIndividual))
    for individual in individuals:
        assert value_sets(project, individual) == value_sets(upstream, individual), individual


def test_the_rules_answer_as_owlrl_on_the_original(upstream):
    """The store's hierarchy rules and an owlrl OWL-RL closure agree on the original files too."""
    individuals = set(upstream.graph.subjects(RDF.type, OWL.NamedIndividual))
    tbox = Graph()
    for triple in upstream.graph.triples((None, None, None)):
        if triple[0] not in individuals:
            tbox.add(triple)
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(tbox)
    light = upstream.uri2lightstring
    for types, predicate, question in (([OWL.Class], RDFS.subClassOf, upstream.super_classes),
                                       ([OWL.ObjectProperty, OWL.DatatypeProperty], RDFS.subPropertyOf,
                                        upstream.super_properties)):
        terms = {s for t in types for s in tbox.subjects(RDF.type, t) if named(s)}
        assert len(terms) > 40
        for term in terms:
            expected = {light(term)} | {light(o) for o in tbox.objects(term, predicate) if named(o)}
            assert set(question(term)) == expected, light(term)
