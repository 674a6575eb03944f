"""Fixtures shared by the unit tests of the world model (no ROS master)."""

import os

import pytest

from skiros2_world_model.core.ontology import Ontology

OWL_DIR = os.path.join(os.path.dirname(__file__), "..", "..", "..", "skiros2", "skiros2", "owl")
"""The project's ontologies (``skiros2/owl``)."""


def load_project_ontology() -> Ontology:
    """A new Ontology with the project's ontologies and their class and property hierarchies."""
    onto = Ontology()
    onto.load_directory(OWL_DIR)
    onto.refresh_hierarchy()
    return onto


@pytest.fixture(scope="module")
def project_ontology() -> Ontology:
    """The project's ontologies, loaded once per test module (a test that changes them takes its own)."""
    return load_project_ontology()


@pytest.fixture
def fresh_project_ontology() -> Ontology:
    """The project's ontologies, loaded for this test alone."""
    return load_project_ontology()
