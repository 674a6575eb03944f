"""Loading skill libraries and assigning implementation instances to tree nodes (reference §3.11).

One SkillInstanciator per skill manager. ``load_library(package)`` imports every module of a Python package and
registers its leaf SkillDescription subclasses -- descriptions and implementations alike (PluginLoader rule: a
class that has subclasses is never registered). ``add_instance(name)`` creates and initialises an implementation;
the instances are what tree nodes run.

Selection: a node asks for a type and optionally an implementation label. With a label, that implementation is
used (added on demand when it is loaded but has no instance yet). Without one, the implementations of the type
are taken in the order they were added; the engine tries the next one when grounding or the pre conditions fail
for one (the original never does). A running instance is never given to a second node: an idle instance of the
same implementation is taken, or a new one is created. An instance is also held for its node from its assignment
until the node's start phase ends (``release``): its state is Idle while ``onStart`` runs, and a start blocked
there (an action client waiting for its server) must not lend it to a second task.
"""

from __future__ import annotations

import threading

import skiros2_common.tools.logger as log
from skiros2_common.core.abstract_skill import SkillDescription, State
from skiros2_common.tools.plugin_loader import PluginLoader

__all__ = ["SkillInstanciator"]

_TAG = "SkillInstanciator"


class SkillInstanciator:
    """Skill libraries, descriptions and implementation instances of one skill manager. Thread-safe.

    Args:
        wmi: the world model interface given to every instance (``init(wmi, instanciator)``).
    """

    def __init__(self, wmi):
        self._wmi = wmi
        self._loader = PluginLoader()
        self._instances = {}  # type -> [instance, ...] in the order they were added
        self._held = {}  # id(instance) -> the wrapper whose start phase holds it
        self._lock = threading.RLock()  # tasks may be built on one thread and ticked on another

    @property
    def wmi(self):
        return self._wmi

    @property
    def plugins(self):
        """The loaded classes (descriptions and implementations)."""
        return self._loader.plugins

    # --- libraries ------------------------------------------------------------------------------
    def load_library(self, package, verbose=False):
        """Imports ``package`` (and every module in it) and registers its skill classes.

        Returns:
            The classes registered by this call.

        Raises:
            ImportError: the package cannot be imported.
        """
        with self._lock:
            new = self._loader.load(package, SkillDescription)
        if verbose:
            log.info(_TAG, f"{package}: {', '.join(c.__name__ for c in new) or 'no skill classes'}")
        return new

    def has_plugin(self, name):
        return self._loader.hasPlugin(name)

    # --- instances ------------------------------------------------------------------------------
    def add_instance(self, name):
        """Creates, initialises and registers an instance of the implementation class ``name``.

        Returns:
            The instance, or None when its ``onInit`` refused to load (a warning says so).

        Raises:
            KeyError: no loaded class has that name, or it is a description.
        """
        with self._lock:
            return self._add(self._loader.getPluginByName(name))

    def duplicate_instance(self, instance):
        """A new instance of the class of ``instance`` (when every instance of it is running)."""
        with self._lock:
            return self._add(type(instance))

    def _add(self, cls):
        instance = cls()
        if not hasattr(instance, "init"):
            raise KeyError(f"'{cls.__name__}' is a skill description, not an implementation "
                           "(a PrimitiveBase or SkillBase)")
        if instance.init(self._wmi, self) is False:
            log.warn(_TAG, f"{cls.__name__}: onInit returned False; the skill is not loaded")
            return None
        self._instances.setdefault(instance.type, []).append(instance)
        return instance

    def get_instances(self, stype=None):
        """The instances of one type, or a dict type -> instances."""
        with self._lock:
            if stype is None:
                return {t: list(v) for t, v in self._instances.items()}
            return list(self._instances.get(stype, []))

    def get_instance(self, label):
        """The first instance whose label is ``label``, or None."""
        with self._lock:
            for instances in self._instances.values():
                for i in instances:
                    if i.label == label:
                        return i
        return None

    def implementations(self, stype):
        """The implementation labels of a type, in the order they were added."""
        labels = []
        for i in self.get_instances(stype):
            if i.label not in labels:
                labels.append(i.label)
        return labels

    # --- assignment -----------------------------------------------------------------------------
    def assign_description(self, wrapper):
        """Gives a SkillWrapper a fresh copy of the description of its type (class name = type without prefix).

        Raises:
            KeyError: no description class of that name is loaded.
        """
        name = wrapper.type.split(":", 1)[-1]
        try:
            cls = self._loader.getPluginByName(name)
        except KeyError:
            raise KeyError(f"Skill {wrapper.type} is not available: no description class '{name}' is loaded "
                           "(is its library in libraries_list?)") from None
        wrapper.setDescription(cls(), wrapper.requested_label)

    def assign_instance(self, wrapper, ignore_list=()):
        """Gives ``wrapper`` a free instance of its implementation.

        The implementation: the wrapper's requested label (added on demand when loaded but without instance),
        or, for label "", the first implementation of the type whose label is not in ``ignore_list``. Within
        it, an instance that is neither running nor held for another wrapper (the wrapper's own one first), else a
        new one. The assigned instance is held for ``wrapper`` until ``release(wrapper)``; an instance it held
        before is let go.

        Returns:
            True if an instance was assigned.
        """
        with self._lock:
            wanted = wrapper.requested_label
            ignore = set(ignore_list)
            instances = self._instances.get(wrapper.type, [])
            if wanted:
                if wanted in ignore:
                    return False
                matching = [i for i in instances if i.label == wanted]
                if not matching:
                    if not self._loader.hasPlugin(wanted):
                        return False
                    added = self._add(self._loader.getPluginByName(wanted))
                    if added is None:
                        return False
                    if added.type != wrapper.type:
                        log.error(_TAG, f"{wanted} implements {added.type}, not {wrapper.type}")
                        return False
                    matching = [added]
            else:
                label = next((i.label for i in instances if i.label not in ignore), None)
                if label is None:
                    return False
                matching = [i for i in instances if i.label == label]
            held = self._held

            def is_free(instance):
                return instance.state != State.Running and held.get(id(instance), wrapper) is wrapper

            current = wrapper.instance
            if current is not None and current in matching and is_free(current):
                chosen = current
            else:
                chosen = next((i for i in matching if is_free(i)), None) or self._add(type(matching[0]))
                if chosen is None:
                    return False
            self._release(wrapper)
            held[id(chosen)] = wrapper
            if chosen is not current:
                wrapper.setInstance(chosen)
            return True

    def release(self, wrapper):
        """Lets go of the instance held for ``wrapper`` (its start phase ended: it runs, or it ended)."""
        with self._lock:
            self._release(wrapper)

    def _release(self, wrapper):
        for key in [k for k, w in self._held.items() if w is wrapper]:
            del self._held[key]
