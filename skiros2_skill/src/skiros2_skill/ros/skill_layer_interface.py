"""Client of every skill manager on the network, found by discovery on ``/skill_managers`` (reference §5.4).

.. code-block:: python

    from skiros2_skill.ros.skill_layer_interface import SkillLayerInterface

    layer = SkillLayerInterface("my_client")
    layer.wait_for_agents(timeout=5.0)
    robot = layer.get_agent("/test_robot")           # or layer.get_agent(robot_element) via skiros:SkillMgr
    if robot is not None:
        robot.execute(skill_list=[robot.get_skill("wait")])

``agent`` and ``get_agent`` return None when no (such) manager is known; they never raise StopIteration or
IndexError (the original's GUI died on both: issue #93 and skiros2_pyrobosim_lib#9).
"""

from __future__ import annotations

import threading
import time

import skiros2_common.tools.logger as log
from skiros2_common.core.vocabulary import SKILL_MGR
from skiros2_common.core.world_element import Element

from .discovery_interface import DiscoveryInterface
from .skill_manager_interface import SkillManagerError, SkillManagerInterface, normalise_manager_name

__all__ = ["SkillLayerInterface"]

_TAG = "SkillLayerInterface"


class SkillLayerInterface(DiscoveryInterface):
    """Tracks the skill managers (one per robot) and gives a SkillManagerInterface for each.

    Args:
        author: named as the author of the commands.
        period: seconds between discovery pings (a manager is gone after two periods without answer).
        ns: the discovery namespace.
    """

    def __init__(self, author="unknown", period=1.0, ns="skill_managers"):
        self._author = author
        self._agents = {}  # name -> SkillManagerInterface
        self._agents_lock = threading.RLock()
        self._agents_changed = threading.Condition(self._agents_lock)
        self._new_changes = False
        self._monitor_cb = None
        self._debug = None
        self.init_discovery(ns, self._on_active, self._on_inactive, period)

    # --- discovery callbacks --------------------------------------------------------------------
    def _on_active(self, name):
        try:
            agent = SkillManagerInterface(name, self._author)
        except SkillManagerError as exc:
            log.warn(_TAG, f"skill manager {name} was announced but does not answer: {exc}")
            with self._discovery_lock:  # let the next announcement try again
                self._discovery_active.discard(name)
            return
        if self._monitor_cb is not None:
            agent.set_monitor_cb(self._monitor_cb)
        if self._debug is not None:
            agent.set_debug(self._debug)
        with self._agents_lock:
            old = self._agents.get(name)
            self._agents[name] = agent
            self._new_changes = True
            self._agents_changed.notify_all()
        if old is not None:
            old.shutdown()
        log.info(_TAG, f"skill manager {name} active ({len(agent.skills)} skills)")

    def _on_inactive(self, name):
        with self._agents_lock:
            agent = self._agents.pop(name, None)
            if agent is not None:
                self._new_changes = True
                self._agents_changed.notify_all()
        if agent is not None:
            agent.shutdown()
            log.info(_TAG, f"skill manager {name} is gone")

    # --- agents ---------------------------------------------------------------------------------
    @property
    def agents(self):
        """Manager name -> SkillManagerInterface of the managers active now (a copy)."""
        with self._agents_lock:
            return dict(self._agents)

    @property
    def agent(self):
        """The first active manager, or None when none is known."""
        with self._agents_lock:
            return next(iter(self._agents.values()), None)

    def has_active_agents(self):
        with self._agents_lock:
            return bool(self._agents)

    @property
    def has_changes(self):
        """True once after the set of managers changed."""
        with self._agents_lock:
            changed, self._new_changes = self._new_changes, False
            return changed

    def get_agent(self, name):
        """The interface of a manager, by name (``/test_robot`` or ``test_robot``) or by robot element (its
        ``skiros:SkillMgr`` property). None when unknown.
        """
        if isinstance(name, Element):
            element = name
            if not element.hasProperty(SKILL_MGR, not_none=True):
                log.warn(_TAG, f"{element.printState()} has no skiros:SkillMgr: not a robot with a skill manager")
                return None
            name = element.getProperty(SKILL_MGR).value
        if not name:
            return None
        with self._agents_lock:
            return self._agents.get(normalise_manager_name(name))

    def wait_for_agents(self, timeout=5.0, names=None):
        """Waits until the managers ``names`` (default: at least one) are active. Returns True if they are."""
        wanted = {normalise_manager_name(n) for n in names} if names else None
        deadline = time.monotonic() + timeout
        with self._agents_lock:
            while True:
                have = set(self._agents)
                if (wanted is None and have) or (wanted is not None and wanted <= have):
                    return True
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                self._agents_changed.wait(min(remaining, 0.2))

    def get_skill_owner(self, skill_name):
        """The interfaces of the managers that have the skill (implementation label)."""
        return [a for a in self.agents.values() if skill_name in a.skills]

    # --- all agents -----------------------------------------------------------------------------
    def set_monitor_cb(self, cb):
        """``cb(TreeProgress)`` for the progress of every manager (those found later included)."""
        self._monitor_cb = cb
        for a in self.agents.values():
            a.set_monitor_cb(cb)

    def set_debug(self, debug):
        """Parameters in the progress of every manager (those found later included)."""
        self._debug = bool(debug)
        for a in self.agents.values():
            a.set_debug(self._debug)

    def print_state(self):
        """A text listing the managers, their skills and tasks (also logged)."""
        lines = []
        for name, a in sorted(self.agents.items()):
            lines.append(f"{name}: skills {', '.join(a.skills) or 'none'}; tasks {a.tasks or 'none'}")
        text = "\n".join(lines) or "no skill manager"
        log.info(_TAG, text)
        return text

    def shutdown(self):
        self.shutdown_discovery()
        for a in self.agents.values():
            a.shutdown()
        with self._agents_lock:
            self._agents.clear()
