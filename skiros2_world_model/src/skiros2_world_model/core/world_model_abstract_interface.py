"""The exception of world model clients and the abstract interface they share.

``WmException`` is what every client of the world model (``OntologyInterface``,
``WorldModelInterface``) raises when a request fails: the service is not available, the server
rejected the request (its message is carried), or the transport broke and reconnecting failed.

``WorldModelAbstractInterface`` lists the scene operations a world model offers, whatever the
transport; code that only needs those (conditions, reasoners) can be given any implementation.
This module imports no rospy.
"""

from .errors import WorldModelError


class WmException(WorldModelError):
    """A world model request that failed.

    Args:
        message: what went wrong, with what to do about it where that is known.
        service: the (resolved) service name the request went to, if any.
        server_message: the error text the server answered with, if it answered.

    ``str(exc)`` is the full message; ``exc.server_message`` is the server's own text (or None).
    """

    def __init__(self, message, service=None, server_message=None):
        super().__init__(message)
        self.service = service
        self.server_message = server_message


class WorldModelAbstractInterface:
    """Scene operations of a world model (the methods ``WorldModelInterface`` implements over ROS).

    Every method raises NotImplementedError here. Elements are
    :class:`skiros2_common.core.world_element.Element`; relations are dicts ``{'src', 'type', 'dst'}``.
    """

    def get_element(self, eid):
        """The element with id ``eid``.

        Raises:
            WmException: no such element.
        """
        raise NotImplementedError

    def add_element(self, e):
        """Adds ``e`` to the scene, writes its new id into it and returns it."""
        raise NotImplementedError

    def update_element(self, e):
        """Replaces the stored element (properties and relations) by ``e``; returns its id, or -1."""
        raise NotImplementedError

    def update_element_properties(self, e, reasoner=""):
        """Replaces the stored properties (those of ``reasoner`` only, if given) by ``e``'s; returns its id, or -1."""
        raise NotImplementedError

    def remove_element(self, e, recursive=True, rel_filter="skiros:sceneProperty", type_filter=""):
        """Removes an element (and, recursively, what it relates to over ``rel_filter``); returns 1, or -1."""
        raise NotImplementedError

    def resolve_elements(self, template):
        """The scene elements that match ``template`` (type or a subclass, label, property values)."""
        raise NotImplementedError

    def set_relation(self, subj, pred, obj, value=True):
        """Adds (value True) or removes (False) the relation ``subj pred obj``; returns True on success."""
        raise NotImplementedError

    def get_relations(self, subj, pred, obj):
        """The relations matching the pattern (``""`` is a wildcard), as dicts ``{'src', 'type', 'dst'}``."""
        raise NotImplementedError

    def get_sub_classes(self, cls, recursive=True):
        """``cls`` and its subclasses."""
        raise NotImplementedError

    def get_sub_properties(self, prop, recursive=True):
        """``prop`` and its sub-properties."""
        raise NotImplementedError
