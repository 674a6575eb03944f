"""Shared fixtures of the skiros2_common unit tests (no ROS master).

``fake_wmi`` is a small test double of the world model interface: it answers from plain Python data
(relation triples, a subclass map, canned query answers) and records every call, so tests can check
what a condition or a primitive asked the world model and what it wrote.
"""

import copy
import logging

import pytest

from skiros2_common.tools.logger import LOGGER_NAME


class FakeWmi:
    """Answers like the world model interface from dicts and records each call as ``(name, *args)``.

    Args:
        relations: ``(subject_id, predicate, object_id)`` triples that hold.
        sub_classes: ``{class: [its sub classes]}`` (``get_sub_classes`` does not add the class itself).
        query_answer: the list ``query_ontology`` returns, or a function of the query text.
    """

    def __init__(self, relations=(), sub_classes=None, query_answer=()):
        self.relations = {tuple(r) for r in relations}
        self.sub_classes = dict(sub_classes or {})
        self.query_answer = query_answer
        self.calls = []
        self._next_id = 100

    def calls_of(self, name):
        """The argument tuples of the recorded calls of one method."""
        return [c[1:] for c in self.calls if c[0] == name]

    # --- reading --------------------------------------------------------------------------------
    def get_relations(self, subj, pred, obj):
        self.calls.append(("get_relations", subj, pred, obj))
        return [{"src": s, "type": p, "dst": o} for s, p, o in sorted(self.relations)
                if subj in ("", s) and pred in ("", p) and obj in ("", o)]

    def get_sub_classes(self, parent_class, recursive=True):
        self.calls.append(("get_sub_classes", parent_class))
        return list(self.sub_classes.get(parent_class, []))

    def query_ontology(self, query):
        self.calls.append(("query_ontology", query))
        answer = self.query_answer(query) if callable(self.query_answer) else self.query_answer
        return list(answer)

    # --- writing --------------------------------------------------------------------------------
    def add_element(self, element):
        """Returns a copy of ``element`` with a fresh id (the server's answer); the argument is unchanged."""
        self.calls.append(("add_element", element))
        added = copy.deepcopy(element)
        added.setUri(self._next_id)
        self._next_id += 1
        return added

    def update_element(self, element):
        self.calls.append(("update_element", element))
        return True

    def update_element_properties(self, element):
        self.calls.append(("update_element_properties", element))
        return True

    def remove_element(self, element):
        self.calls.append(("remove_element", element))
        return True

    def set_relation(self, subj, pred, obj, value=True):
        self.calls.append(("set_relation", subj, pred, obj, value))
        if value:
            self.relations.add((subj, pred, obj))
        else:
            self.relations.discard((subj, pred, obj))
        return True


@pytest.fixture
def fake_wmi():
    """A factory: ``fake_wmi(relations=..., sub_classes=..., query_answer=...)``."""
    return FakeWmi


@pytest.fixture
def errors(caplog):
    """The ERROR messages written on the SkiROS2 logger during the test (a live list)."""
    caplog.set_level(logging.DEBUG, logger=LOGGER_NAME)

    class _Errors:
        def __call__(self):
            return [r.getMessage() for r in caplog.records
                    if r.name == LOGGER_NAME and r.levelno >= logging.ERROR]

        def clear(self):
            caplog.clear()

    return _Errors()
