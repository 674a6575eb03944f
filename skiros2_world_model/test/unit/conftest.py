"""Fixtures shared by the unit tests of the world model (no ROS master)."""

import os

import pytest

from skiros2_world_model.core.ontology import Ontology

OWL_DIR = os.path.join(os.path.dirname(__file__), "..", "..", "..", "skiros2", "skiros2", "owl")
"""The project's ontologies (``skiros2/owl``)."""


@pytest.fixture(scope="module")
def project_ontology() -> Ontology:
    """The project's ontologies, loaded once per test module with their class and property hierarchies."""
    onto = Ontology()
    onto.load_directory(OWL_DIR)
    onto.refresh_hierarchy()
    return onto
