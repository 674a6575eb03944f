"""The errors of the world model: one base class for everything the store, its files and its clients refuse.

``WorldModelError`` is raised by the server side (the scene store, the ontology store, the journal, Turtle files)
and is the base of the client's ``WmException`` (``world_model_abstract_interface``), so that code which talks to
either can catch what it means: ``except WorldModelError`` for any refused world-model operation.
"""

__all__ = ["WorldModelError"]


class WorldModelError(Exception):
    """A refused or failed world-model operation; the message says what was wrong. Nothing was changed."""
