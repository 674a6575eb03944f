"""The GUI's connection to SkiROS2: world model, skill managers, progress, commands. No Qt in here.

One :class:`Backend` per process is shared by every plugin instance (:func:`acquire` / :func:`release`),
so the skills, world-model and logs plugins opened together in rqt see one scene, one progress stream
and one log. The threads:

- a *connector* thread waits for the ROS node, then for the world model (``WorldModelInterface``, retried
  every second: the window is open meanwhile and says what it waits for), follows ``wm/get`` (a world
  model that goes away and comes back is resynchronised), follows the skill managers
  (``SkillLayerInterface``: managers that come, go, restart), and marks the tasks of a vanished
  manager lost;
- rospy's callback threads only hand data over: ``wm/monitor`` messages go to the
  :class:`~skiros2_gui.core.scene.SceneModel`, progress messages to the
  :class:`~skiros2_gui.core.progress.ProgressMerger` and the task log book;
- every service call runs on a :class:`~skiros2_gui.core.calls.CallRunner` lane with a timeout.

The GUI thread calls :meth:`Backend.pump` from a timer (10 Hz): it reports the calls past their deadline,
and hands the listeners what changed since the last pump (tasks, log lines, scene revision). Listeners
implement ``on_backend(event, data)``; events: ``status`` ``(component, level, text)``, ``agents``
(``{manager: {label: SkillHolder}}``), ``skill_classes`` (``{class: parent}``), ``tick_rates``,
``progress`` ``(changed, removed)``, ``log`` ``(records, count)`` (the newest records ``[(wall_time,
NodeProgress)]`` and how many arrived since the last pump), ``scene`` (revision),
``predicates`` (TreePredicates), ``notice`` ``(level, text)``.
"""

from __future__ import annotations

import collections
import os
import socket
import threading
import time
import urllib.parse
import xmlrpc.client

import rosgraph
import rosgraph.network
import rospy
from std_msgs.msg import String

import skiros2_common.ros.utils as utils
import skiros2_common.tools.logger as log
from skiros2_common.core import world_element
from skiros2_common.ros.graph import TimeoutTransport
from skiros2_gui.core.calls import CallRunner
from skiros2_gui.core.log_format import TaskLogBook
from skiros2_gui.core.progress import NodeProgress, ProgressMerger
from skiros2_gui.core.scene import RESYNC, MonitorEvent, SceneModel, TreePredicates

__all__ = ["Backend", "CommandError", "acquire", "current", "release"]

_TAG = "skiros_gui"
OK, WAITING, ERROR = "ok", "waiting", "error"
DEFAULT_LOG_FOLDER = os.path.join("~", ".skiros", "logs")
WM_TIMEOUT = 8.0         # s for a world-model call from the GUI
COMMAND_TIMEOUT = 8.0    # s for a skill manager command (preempt waits up to 5 s for the task to end)
LOG_LINES_PER_PUMP = 200  # newest log records handed to the views per pump (a screen shows a few dozen)
LOST_AFTER = 4.0         # s without progress: a running task's manager is gone (paused tasks report every 1 s)


class CommandError(Exception):
    """A command the GUI could not send (the message says why and what to do)."""


def _service_exists(name, timeout=1.0):
    """True if the master knows the service and its server accepts a connection (a killed server stays registered
    with the master). Both with timeouts: the master may be down, the server stopped."""
    try:
        proxy = xmlrpc.client.ServerProxy(rosgraph.get_master_uri(), transport=TimeoutTransport(timeout))
        code, _, uri = proxy.lookupService(rospy.get_name(), name)
        if code != 1:
            return False
        host, port = urllib.parse.urlsplit(uri).hostname, urllib.parse.urlsplit(uri).port
        with socket.create_connection((host, port), timeout=timeout) as s:
            # rospy's own probe (wait_for_service): the server drops it without a log line
            rosgraph.network.write_ros_handshake_header(s, {"probe": "1", "md5sum": "*", "service": name,
                                                            "callerid": rospy.get_name()})
            return True
    except (OSError, ValueError, xmlrpc.client.Error):
        return False


def master_online(timeout=1.0):
    """True if the ROS master answers (within ``timeout`` seconds)."""
    try:
        proxy = xmlrpc.client.ServerProxy(rosgraph.get_master_uri(), transport=TimeoutTransport(timeout))
        code, _, _ = proxy.getPid("/skiros_gui")
        return code == 1
    except (OSError, xmlrpc.client.Error):
        return False


def node_from_msg(p):
    """``skiros2_msgs/SkillProgress`` -> NodeProgress (parameters kept as their JSON texts)."""
    params = tuple(m.param for m in p.params) if p.params else None
    return NodeProgress(p.robot, p.task_id, p.id, p.parent_id, p.parent_label, p.type, p.label, p.processor, p.state,
                        p.progress_code, p.progress_period, p.progress_time, p.progress_message, params)


class Backend:
    """See the module docstring.

    Args:
        post: ``post(fn)`` runs ``fn()`` on the GUI thread (thread-safe).
        author: named as the author of the GUI's world-model changes and commands.
    """

    def __init__(self, post, author="skiros_gui"):
        self.post = post
        self.author = author
        self.runner = CallRunner(post)
        self.scene = SceneModel()
        self.predicates = TreePredicates()
        self.merger = ProgressMerger()
        self.logbook = TaskLogBook(DEFAULT_LOG_FOLDER)
        self.status = {}
        self.agents = {}
        self.skill_classes = {}
        self.tick_rates = {}
        self.wmi = None
        self.layer = None
        self.markers_ns = "wm_markers"
        self.wm_timeout = WM_TIMEOUT
        self.command_timeout = COMMAND_TIMEOUT
        self._listeners = []
        self._log = collections.deque(maxlen=20000)
        self._log_seq = 0
        self._log_taken = 0
        self._log_lock = threading.Lock()
        self._scene_revision = -1
        self._stop = threading.Event()
        self._highlight_pub = None
        self._debug = False
        self._wm_up = False
        self._ontology_types = set()
        self._thread = threading.Thread(target=self._run, name="skiros_gui-connector", daemon=True)
        self._thread.start()

    # --- listeners (GUI thread) ---------------------------------------------------------------------
    def add_listener(self, listener):
        """``listener.on_backend(event, data)`` is called on the GUI thread; it gets the current state at once."""
        self._listeners.append(listener)
        for component, (level, text) in self.status.items():
            listener.on_backend("status", (component, level, text))
        listener.on_backend("predicates", self.predicates)
        listener.on_backend("agents", dict(self.agents))
        listener.on_backend("skill_classes", dict(self.skill_classes))
        listener.on_backend("progress", ({t.key: t for t in self.merger.tasks()}, set()))
        listener.on_backend("scene", self.scene.revision)

    def remove_listener(self, listener):
        if listener in self._listeners:
            self._listeners.remove(listener)

    def _emit(self, event, data):
        for listener in list(self._listeners):
            try:
                listener.on_backend(event, data)
            except RuntimeError as exc:
                if "has been deleted" in str(exc):        # a Qt view destroyed without shutdown(): forget it
                    self.remove_listener(listener)
                else:
                    log.error(_TAG, f"{type(listener).__name__} failed on {event}: {exc}")
            except Exception as exc:  # noqa: BLE001 - one broken view must not stop the others
                log.error(_TAG, f"{type(listener).__name__} failed on {event}: {type(exc).__name__}: {exc}")

    def _post_event(self, event, data):
        self.post(lambda: self._emit(event, data))

    def _set_status(self, component, level, text):
        if self.status.get(component) == (level, text):
            return
        self.status[component] = (level, text)
        if level == ERROR:
            log.warn(_TAG, text)
        elif level == OK:
            log.info(_TAG, text)
        self._post_event("status", (component, level, text))

    def clear_log(self):
        with self._log_lock:
            self._log.clear()

    def recent_log(self):
        """The newest progress records ``[(wall_time, NodeProgress)]`` (at most 20000), oldest first."""
        with self._log_lock:
            records = list(self._log)
        return [(wall, NodeProgress._make(fields)) for wall, fields in records]

    def notice(self, level, text):
        """A message for the user (shown in the status line of the views); from any thread."""
        if level == ERROR:
            log.warn(_TAG, text)
        self._post_event("notice", (level, text))

    def pump(self):
        """Hands the listeners what changed (GUI thread, from a timer)."""
        self.runner.check_deadlines()
        changed, removed = self.merger.take_changes()
        if changed or removed:
            self._emit("progress", (changed, removed))
        with self._log_lock:
            new = self._log_seq - self._log_taken
            self._log_taken = self._log_seq
            if new > 0:
                shown = min(new, LOG_LINES_PER_PUMP, len(self._log))
                records = [self._log[-i] for i in range(shown, 0, -1)]
        if new > 0:
            self._emit("log", ([(wall, NodeProgress._make(fields)) for wall, fields in records], new))
        revision = self.scene.revision
        if revision != self._scene_revision:
            self._scene_revision = revision
            self._emit("scene", revision)

    # --- the connector thread ---------------------------------------------------------------------------
    def _run(self):
        try:
            self._wait_for_node()
            if self._stop.is_set():
                return
            self._start_ros()
            last_check = 0.0
            while not self._stop.is_set() and not rospy.is_shutdown():
                now = time.monotonic()
                if now - last_check >= 1.0:
                    last_check = now
                    self._check_master()
                    self._check_world_model()
                    self._check_tasks()
                self._check_agents()
                self._stop.wait(0.25)
        except Exception as exc:  # noqa: BLE001 - say it in the window: the views stay usable
            log.error(_TAG, f"The GUI's connection thread stopped: {type(exc).__name__}: {exc}")
            self._set_status("ros", ERROR, f"The GUI lost its ROS connection thread ({exc}); restart the GUI.")

    def _wait_for_node(self):
        while not self._stop.is_set() and not (rospy.core.is_initialized() and master_online()):
            self._set_status("ros", WAITING, f"Waiting for the ROS master at {rosgraph.get_master_uri()} "
                                             "(start roscore or roslaunch skiros2 skiros.launch)")
            self._stop.wait(0.2)
        if not self._stop.is_set():
            self._set_status("ros", OK, f"ROS node {rospy.get_name()} on {rosgraph.get_master_uri()}")

    def _start_ros(self):
        from skiros2_skill.ros.skill_layer_interface import SkillLayerInterface

        self._highlight_pub = rospy.Publisher(f"{self.markers_ns}/highlight", String, queue_size=1, latch=True)
        self._set_status("skills", WAITING, "No skill manager found yet (discovery on /skill_managers): start one "
                                            "with roslaunch skiros2 skiros.launch")
        self.layer = SkillLayerInterface(self.author)
        self.layer.set_monitor_cb(self._on_progress)
        self._wm_service = rospy.names.resolve_name("wm/get")
        self._connect_world_model()

    def _check_master(self):
        if master_online():
            self._set_status("ros", OK, f"ROS node {rospy.get_name()} on {rosgraph.get_master_uri()}")
        else:
            self._set_status("ros", ERROR, f"The ROS master at {rosgraph.get_master_uri()} does not answer: "
                                           "waiting for it to come back")

    # --- world model ----------------------------------------------------------------------------------
    def _connect_world_model(self):
        from skiros2_world_model.ros.world_model_interface import WmException, WorldModelInterface

        if not _service_exists(self._wm_service):
            self._set_status("wm", WAITING, f"Waiting for the world model ({self._wm_service} is not there yet: "
                                            "roslaunch skiros2 skiros.launch starts it)")
            return
        try:
            wmi = WorldModelInterface(self.author, make_cache=False, wait_timeout=1.0)
        except WmException as exc:
            self._set_status("wm", WAITING, f"Waiting for the world model: {exc}")
            return
        self.wmi = wmi
        self._wm_up = True
        wmi.set_monitor_cb(self._on_monitor)
        self._set_status("wm", OK, f"World model connected ({self._wm_service})")
        self.request_scene()
        self.wm_call(self._fetch_predicates, self._got_predicates, what="ontology relations", key="predicates")
        self.wm_call(lambda _wmi: world_element.reasoners.ensure_loaded(), what="loading the reasoner plugins",
                     key="reasoners", on_error=lambda exc: log.warn(_TAG, f"Reasoner plugins not loaded: {exc}"))

    def _check_world_model(self):
        if self.wmi is None:
            self._connect_world_model()
            return
        up = _service_exists(self._wm_service)
        if up and not self._wm_up:
            self._wm_up = True
            self._set_status("wm", OK, f"World model connected again ({self._wm_service})")
            self.request_scene()
        elif not up and self._wm_up:
            self._wm_up = False
            self._set_status("wm", ERROR, f"The world model stopped ({self._wm_service} is gone): the scene shown "
                                          "is the last one seen; waiting for it to come back")
        elif up and self.scene.snapshot_id is None and not self.runner.pending("wm"):
            self.request_scene()         # an earlier fetch failed

    def _on_monitor(self, msg):
        """wm/monitor (rospy thread): decode and hand to the scene model."""
        try:
            elements = [utils.msg2element(m) for m in msg.elements]
        except Exception as exc:  # noqa: BLE001 - a message we cannot read: read the scene instead
            log.warn(_TAG, f"Cannot decode a wm/monitor message ({exc}): reading the scene again")
            self.request_scene()
            return
        event = MonitorEvent(msg.prev_snapshot_id, msg.snapshot_id, msg.action, elements,
                             [(r.subjectId, r.predicate, r.objectId) for r in msg.relation])
        if self.scene.apply(event) == RESYNC:
            self.request_scene()

    def request_scene(self):
        """Reads the whole scene again (coalesced: one fetch runs at a time)."""
        if self.wmi is None:
            return
        self.scene.begin_resync()
        self.wm_call(lambda wmi: wmi.get_scene(), self._got_scene, self._scene_failed, what="reading the scene",
                     key="scene", timeout=max(15.0, self.wm_timeout))

    def _got_scene(self, result):
        elements, snapshot = result
        if self.scene.reset(elements, snapshot) == RESYNC:
            self.request_scene()

    def _scene_failed(self, exc):
        self.scene.fail_resync()
        self._set_status("wm", ERROR, f"Cannot read the scene: {exc}")

    @staticmethod
    def _fetch_predicates(wmi):
        return TreePredicates(spatial=set(wmi.get_sub_properties("skiros:spatiallyRelated")),
                              skill_parts=set(wmi.get_sub_properties("skiros:skillProperty")))

    def _got_predicates(self, predicates):
        self.predicates = predicates
        self._emit("predicates", predicates)

    def wm_call(self, fn, on_done=None, on_error=None, what="world model call", key=None, timeout=None):
        """Runs ``fn(wmi)`` off the GUI thread; ``on_done(result)`` / ``on_error(exception)`` on the GUI thread.

        ``timeout`` defaults to ``wm_timeout`` (8 s); a call not answered by then is reported as timed out."""
        def call():
            wmi = self.wmi
            if wmi is None:
                raise CommandError("The world model is not connected yet (see the status line)")
            return fn(wmi)

        def failed(exc):
            if on_error is not None:
                on_error(exc)
            else:
                self._emit("notice", (ERROR, f"{what} failed: {exc}"))

        return self.runner.submit(call, on_done, failed, timeout=timeout or self.wm_timeout, key=key, lane="wm",
                                  what=what)

    def highlight(self, element_id):
        """Shows the element's marker highlighted in RViz (the world model's marker server), "" for none."""
        if self._highlight_pub is not None:
            self._highlight_pub.publish(String(data=element_id or ""))

    # --- skill managers --------------------------------------------------------------------------------
    def _check_agents(self):
        layer = self.layer
        if layer is None or not layer.has_changes:
            return
        agents = {name: agent.skills for name, agent in layer.agents.items()}
        for gone in set(self.agents) - set(agents):
            self.merger.mark_lost(robot=gone)
        self.agents = agents
        if agents:
            self._set_status("skills", OK, f"Skill managers: {', '.join(sorted(agents))}")
        else:
            self._set_status("skills", WAITING, "No skill manager running (discovery on /skill_managers): start one "
                                                "with roslaunch skiros2 skiros.launch")
        self._post_event("agents", dict(agents))
        types = {h.type for skills in agents.values() for h in skills.values()}
        if types - self._ontology_types:
            self._ontology_types |= types
            self.wm_call(self._fetch_skill_classes, self._got_skill_classes, what="skill categories",
                         key="skill_classes")

    @staticmethod
    def _fetch_skill_classes(wmi):
        rows = wmi.query_ontology("SELECT ?c ?p WHERE { ?c rdfs:subClassOf ?p . ?p rdfs:subClassOf* skiros:Skill . "
                                  "FILTER(isIRI(?c) && isIRI(?p) && ?c != ?p) }")
        parents = {}
        for row in rows:
            parts = row.split()
            if len(parts) == 2:
                parents.setdefault(parts[0], parts[1])
        return parents

    def _got_skill_classes(self, parents):
        self.skill_classes = parents
        self._emit("skill_classes", dict(parents))

    def _check_tasks(self):
        self.merger.mark_lost(silent_for=LOST_AFTER)
        layer = self.layer
        if layer is not None:
            rates = {name: agent.get_tick_rate() for name, agent in layer.agents.items()}
            if rates != self.tick_rates:
                self.tick_rates = rates
                self._post_event("tick_rates", dict(rates))

    def _on_progress(self, msg):
        """A manager's ~monitor (rospy thread): merge, log, record."""
        nodes = [node_from_msg(p) for p in msg.progress]
        if not nodes:
            return
        updates = self.merger.feed(nodes[0].robot, nodes)
        with self._log_lock:
            for u in updates:
                for n in u.changed:
                    # plain tuples of plain values: untracked by the garbage collector (see NodeProgress)
                    self._log.append((u.wall_time, tuple(n)))
                    self._log_seq += 1
        for u in updates:
            self.logbook.record(u, u.nodes)
        if self.logbook.error:
            error, self.logbook.error = self.logbook.error, ""
            self.notice(ERROR, error)

    def _agent(self, manager):
        layer = self.layer
        agent = layer.get_agent(manager) if layer is not None else None
        if agent is None:
            known = ", ".join(sorted(layer.agents)) if layer is not None and layer.agents else "none"
            raise CommandError(f"The skill manager {manager} is not running (running: {known})")
        return agent

    def _manager_call(self, manager, fn, what, on_done, on_error):
        """Runs ``fn(agent)`` on the manager's lane; a task id below 0 is the manager's refusal."""
        def call():
            tid = fn(self._agent(manager))
            if tid < 0:
                raise CommandError(f"{manager} refused {what} (its log says why: a parameter value, a missing "
                                   "skill, a task that ended)")
            return tid

        return self.runner.submit(call, on_done, on_error, timeout=self.command_timeout, lane=manager,
                                  what=f"{what} on {manager}")

    def start_skill(self, manager, holder, on_done=None, on_error=None, tick_once=False):
        """Starts a skill (a SkillHolder) as a new task on ``manager`` (its owner); ``on_done(task_id)``."""
        def start(agent):
            return agent.tick_once(-1, [holder]) if tick_once else agent.execute(-1, [holder])

        return self._manager_call(manager, start, f"starting {holder.name}", on_done, on_error)

    def task_command(self, manager, action, task_id, on_done=None, on_error=None):
        """``pause``, ``resume``, ``preempt`` or ``tick_once`` for one task of ``manager``."""
        def command(agent):
            return {"pause": agent.pause_one, "preempt": agent.preempt_one, "resume": agent.execute,
                    "tick_once": agent.tick_once}[action](task_id)

        return self._manager_call(manager, command, f"{action.replace('_', ' ')} task {task_id}", on_done, on_error)

    def set_debug(self, debug):
        """Parameters (blackboard values) in the progress of every manager, those found later included."""
        self._debug = bool(debug)

        def call():
            if self.layer is None:
                raise CommandError("No ROS connection yet")
            self.layer.set_debug(self._debug)
            return self._debug

        return self.runner.submit(call, timeout=self.command_timeout, lane="debug", key="debug",
                                  what="switching 'show running parameters'",
                                  on_error=lambda exc: self._emit("notice", (ERROR, str(exc))))

    # --- end ---------------------------------------------------------------------------------------------
    def shutdown(self):
        self._stop.set()
        self.runner.stop()
        if self.wmi is not None:
            try:
                self.wmi.set_monitor_cb(None)
            except Exception:  # noqa: BLE001,S110 - going away anyway
                pass
        if self.layer is not None:
            self.layer.set_monitor_cb(None)
            self.layer.shutdown()
        if self._highlight_pub is not None:
            self._highlight_pub.unregister()
        self.logbook.close()
        self._thread.join(2.0)


_shared = {"backend": None, "refs": 0}
_shared_lock = threading.Lock()


def acquire(post, author="skiros_gui"):
    """The process's Backend (made on first use with ``post``); pair each call with :func:`release`."""
    with _shared_lock:
        if _shared["backend"] is None:
            _shared["backend"] = Backend(post, author)
        _shared["refs"] += 1
        return _shared["backend"]


def release(backend):
    """Drops one use; the last one shuts the Backend down."""
    with _shared_lock:
        if _shared["backend"] is not backend:
            return
        _shared["refs"] -= 1
        if _shared["refs"] <= 0:
            _shared["backend"] = None
            _shared["refs"] = 0
            backend.shutdown()


def current():
    """The process's Backend, or None."""
    with _shared_lock:
        return _shared["backend"]
