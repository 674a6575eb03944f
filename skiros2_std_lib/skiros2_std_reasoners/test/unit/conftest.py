"""Fixtures of the spatial reasoner's unit tests: the real scene store (no ROS master) and a fake tf."""

from pathlib import Path

import genpy
import pytest

from skiros2_common.core.world_element import reasoners
from skiros2_std_reasoners.aau_spatial_reasoner import AauSpatialReasoner

REPO_ROOT = Path(__file__).resolve().parents[4]
OWL_DIR = REPO_ROOT / "skiros2" / "skiros2" / "owl"


class FakeTf:
    """Records what the reasoner publishes and answers lookups from a dict ``(target, source) -> pose``."""

    def __init__(self):
        self.sent = []
        self.frames = {}
        self.time = 100.0
        self.step = 0.04

    def publish(self, transforms):
        self.sent.append([(t.header.frame_id, t.child_frame_id, t.header.stamp.to_sec(),
                           (t.transform.translation.x, t.transform.translation.y, t.transform.translation.z),
                           (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
                            t.transform.rotation.w)) for t in transforms])

    def now(self):
        self.time += self.step
        return genpy.Time.from_sec(self.time)

    def lookup(self, target, source, timeout=0.0):
        return self.frames.get((target, source))

    def close(self):
        pass

    def last(self):
        """{child: (parent, position, orientation)} of the last message."""
        return {c: (p, pos, q) for p, c, _s, pos, q in self.sent[-1]} if self.sent else {}


@pytest.fixture
def fake_tf():
    return FakeTf()


@pytest.fixture(scope="session")
def ontology():
    from skiros2_world_model.core.ontology import Ontology
    onto = Ontology()
    onto.load_directory(OWL_DIR)
    return onto


@pytest.fixture
def reasoner(fake_tf):
    """A reasoner with a fake tf, registered for ``Element.getData`` during the test (the registry is restored)."""
    saved = {k: dict(getattr(reasoners, k)) for k in ("by_name", "by_data_code", "by_relation", "by_property")}
    saved_loaded = reasoners.loaded
    r = AauSpatialReasoner(tf=fake_tf)
    reasoners.register(r)
    yield r
    for k, v in saved.items():
        setattr(reasoners, k, v)
    reasoners.loaded = saved_loaded


@pytest.fixture
def store(ontology, reasoner, fake_tf):
    """A WorldModel scene hosting the reasoner (tf faked), reset to skiros:Scene-0; ``store.changes`` records
    the listener calls ``(action, [ids], relation, author)``."""
    from skiros2_world_model.core.world_model import WorldModel
    wm = WorldModel(ontology)
    wm.add_reasoner(reasoner)
    wm.reset()
    wm.changes = []
    wm.add_listener(lambda a, es, rel, author: wm.changes.append((a, [e.id for e in es], rel, author)))
    yield wm
    reasoner.stop()
