"""The skill manager of one robot: loads skill libraries, registers the robot and its skills in the world model,
runs tasks (skill trees) at a fixed rate and serves them over ROS (reference §5).

Node ``/<robot_name>`` (``rosrun skiros2_skill skill_manager_node __name:=test_robot``, or ``skill_mgr.launch``):

- services ``~get_skills`` (ResourceGetDescriptions), ``~command`` (SkillCommand: start, pause, preempt,
  tick_once; the response carries the execution id acted on);
- topics ``~monitor`` (TreeProgress, one message per task and tick, carrying that task's tree only),
  ``~tick_rate`` (std_msgs/Empty, one per tick loop), ``~set_debug`` (std_msgs/Bool: parameters in the progress);
- discovery: answers ``/skill_managers/discovery`` with its name (``/test_robot``) on ``/skill_managers/description``;
- params ``~prefix``, ``~verbose``, ``~libraries_list``, ``~skill_list``, ``~primitive_list``, ``~tick_rate``
  (Hz, default 25), ``~tick_deadline`` (s one task's tick may hold the others, default 0.1), ``~wm_timeout`` (s to
  wait for the world model at start, default 60).

Programmatic use (tests, other nodes) goes through :class:`SkillManager`; the ROS side is :class:`SkillManagerNode`.

Every task has its own blackboard, whose ``Robot`` is this manager's robot element: grounding never picks the
robot of another manager sharing the world model. One ticker thread ticks every task; a task that is started
(or preempted) is ticked at once, without waiting for the next period. A task whose tick blocks is left to its
own thread after ``~tick_deadline`` and reported as blocked, while the others go on (``core/ticker.py``).
"""

from __future__ import annotations

import collections
import copy
import threading
import time

import skiros2_common.ros.utils as utils
import skiros2_common.tools.logger as log
from skiros2_common.core.abstract_skill import SkillCore, State
from skiros2_common.core.params import Param, ParamHandler, ParamTypes
from skiros2_common.core.world_element import SELF, Element
from skiros2_common.ros.utils import DeserializationError
from skiros2_skill.core.instanciator import SkillInstanciator
from skiros2_skill.core.param_checks import non_finite
from skiros2_skill.core.skill import Root, SkillWrapper, normalise_skill_type
from skiros2_skill.core.task import Task
from skiros2_skill.core.ticker import DEFAULT_TICK_DEADLINE, DEFAULT_TICK_RATE, Ticker, positive_number

from .progress import ProgressEncoder, i16, tree_progress
from .utils import SkillHolder, copy_params

__all__ = ["CommandError", "ParameterError", "SkillLoadError", "SkillManager", "SkillManagerNode", "Ticker", "main"]

_TAG = "SkillManager"
SCENE_ROOT = "skiros:Scene-0"
PREEMPT_WAIT = 5.0
HEARTBEAT = 1.0  # s: the progress of a paused or blocked task is published this often
RELEASE_DELAY = 1000  # finished tasks before a task id is handed out again


class SkillLoadError(Exception):
    """A skill library or a skill cannot be loaded; the message names it and says what to check."""


class CommandError(Exception):
    """A command that cannot be carried out; the message says why."""


class ParameterError(ValueError):
    """A node parameter with a value the node cannot use; the message names it."""


def _refuse_non_finite(param, skill):
    """CommandError when a value of ``param`` is or holds NaN or infinity."""
    values = param.values
    bad = non_finite(values[0] if len(values) == 1 else values)
    if bad:
        raise CommandError(f"parameter '{param.key}' of {skill} is {bad}: numbers must be finite (NaN and infinity "
                           "are refused)")


def camelize(name):
    """``skiros2_std_skills`` -> ``Skiros2StdSkills`` (the class names of the skill hierarchy, reference §5.2)."""
    return "".join(part[:1].upper() + part[1:] for part in name.split("_") if part)


class _TaskEntry:
    __slots__ = ("task", "urgent", "done", "author", "error", "published", "busy", "abandoned")

    def __init__(self, task, author):
        self.task = task
        self.author = author
        self.urgent = True
        self.done = threading.Event()
        self.error = None
        self.published = 0.0
        self.busy = False  # a thread ticks it now
        self.abandoned = False  # preempted while blocked, and given up on (its tick never returned)


class SkillManager:
    """Skills and tasks of one robot (reference §5).

    Args:
        prefix: the ontology prefix of the robot individual ("" = the world model's default, ``skiros``).
        agent_name: the robot's full name, e.g. ``skiros:test_robot`` (the template individual and the label of
            the robot element).
        verbose: log each loaded library and skill.
        wmi: the world model interface (default: a new cached WorldModelInterface).
        node_name: the name clients reach the manager by (default ``rospy.get_name()``, e.g. ``/test_robot``):
            written to the robot's ``skiros:SkillMgr`` and used by discovery, so that
            ``SkillLayerInterface.get_agent(robot_element)`` finds this manager.
        tick_rate: ticks per second (default 25).
        tick_deadline: seconds one task's tick may take before the other tasks are ticked without waiting for it
            (on a new ticker thread); such a task is reported as blocked in its progress (default 0.1).

    Raises:
        WmException: the world model is not reachable, or refused the robot.
    """

    def __init__(self, prefix, agent_name, verbose=True, wmi=None, node_name=None, tick_rate=DEFAULT_TICK_RATE,
                 tick_deadline=DEFAULT_TICK_DEADLINE):
        if wmi is None:
            from skiros2_world_model.ros.world_model_interface import WorldModelInterface

            wmi = WorldModelInterface(agent_name, make_cache=True)
        if node_name is None:
            import rospy

            node_name = rospy.get_name()
        self._prefix = prefix or "skiros"
        self._agent_name = agent_name
        self._node_name = node_name
        self._verbose = verbose
        self._wmi = wmi
        self._wmi.set_default_prefix(self._prefix)
        self._instanciator = SkillInstanciator(self._wmi)
        self._skills = {}  # implementation label -> SkillHolder
        self._skill_elements = {}  # implementation label -> element id
        self._known_classes = set()
        self._tasks = {}  # id -> _TaskEntry, in start order
        self._ended_ids = collections.deque()
        self._recent = {}  # id -> _TaskEntry of the last 100 tasks that ended
        self._lock = threading.RLock()
        self._progress_observers = []
        self._tick_observers = []
        self._shutdown = False
        self._robot = None
        self._ticker = Ticker(self, tick_rate, tick_deadline)
        self._register_agent()
        self._ticker.start()

    # --- properties -----------------------------------------------------------------------------
    @property
    def name(self):
        """The node name clients use (e.g. ``/test_robot``)."""
        return self._node_name

    @property
    def agent_name(self):
        """The robot's full name (e.g. ``skiros:test_robot``)."""
        return self._agent_name

    @property
    def robot(self):
        """A copy of the robot element."""
        return copy.deepcopy(self._robot)

    @property
    def skills(self):
        """Implementation label -> SkillHolder of every loaded skill."""
        return dict(self._skills)

    @property
    def skill_elements(self):
        """Implementation label -> id of its skill element in the world model."""
        return dict(self._skill_elements)

    @property
    def instanciator(self):
        return self._instanciator

    @property
    def wmi(self):
        return self._wmi

    @property
    def tick_rate(self):
        return self._ticker.rate

    @tick_rate.setter
    def tick_rate(self, rate):
        self._ticker.rate = rate

    @property
    def ticker(self):
        """The Ticker (its ``loops``, ``restarts`` and ``detached`` counters)."""
        return self._ticker

    @property
    def tasks(self):
        """Task id -> Task of the tasks that run (or are paused)."""
        with self._lock:
            return {tid: e.task for tid, e in self._tasks.items()}

    def has_tasks(self):
        with self._lock:
            return bool(self._tasks)

    # --- robot ----------------------------------------------------------------------------------
    def _register_agent(self):
        """Finds the robot element by label, or instanciates it from its template (reference §5.1)."""
        wmi = self._wmi
        name = self._agent_name
        robot = wmi.resolve_element(Element("cora:Robot", name))
        if robot is not None:
            log.info(_TAG, f"Found robot {robot.id} ({name}) in the world model: reusing it")
            for r in robot.getRelations(subj=SELF, pred="skiros:hasSkill"):
                self._remove_element(r["dst"], f"skill {r['dst']} left by a previous run")
        else:
            template = None
            try:
                template = wmi.get_template_element(name)
            except Exception as exc:  # WmException: no template individual of that name
                log.debug(_TAG, f"no template {name}: {exc}")
            in_scene = [{"src": SCENE_ROOT, "type": "skiros:contain", "dst": SELF}]
            if template is not None:
                robot = wmi.instanciate(name, recursive=True, relations=in_scene)
                starts = template.getRelations(subj=SELF, pred="skiros:hasStartLocation")
                if starts:
                    location = wmi.instanciate(starts[0]["dst"], False, in_scene)
                    wmi.set_relation(robot.id, "skiros:at", location.id)
                log.info(_TAG, f"Instanciated robot {robot.id} from the template {name}")
            else:
                log.warn(_TAG, f"No robot {name} in the world model and no template individual {name} in the "
                               "ontology: adding a bare cora:Robot. Give it devices in a robot description file "
                               "(an owl:NamedIndividual of type cora:Robot in the world model's workspace_dir).")
                robot = Element("cora:Robot", name)
                robot.addRelation(SCENE_ROOT, "skiros:contain", SELF)
                wmi.add_element(robot)
        robot = wmi.get_element(robot.id)
        robot.setProperty("skiros:SkillMgr", self._node_name)
        wmi.update_element_properties(robot)
        self._robot = wmi.get_element(robot.id)
        log.info(_TAG, f"Registered robot {self._robot.id} ({name}), skiros:SkillMgr {self._node_name}")

    def _remove_element(self, eid, what):
        """Removes an element and what it reaches over sceneProperty. False when the world model is unreachable."""
        try:
            self._wmi.remove_element(eid, recursive=True)
        except Exception as exc:  # WmException: already gone (the server answered), or no server
            log.debug(_TAG, f"removing {what}: {exc}")
            return getattr(exc, "server_message", None) is not None
        return True

    # --- skills ---------------------------------------------------------------------------------
    def load_skills(self, package):
        """Loads a skill library (a Python package). Returns the names of the classes found.

        Raises:
            SkillLoadError: the package cannot be imported.
        """
        try:
            classes = self._instanciator.load_library(package)
        except ImportError as exc:
            raise SkillLoadError(f"Cannot load the skill library '{package}': {exc}. Check that the package is "
                                 "built (catkin) and on the PYTHONPATH of the skill manager (source the "
                                 "workspace's setup file), and that the name in libraries_list is its Python "
                                 "package name.") from None
        except Exception as exc:
            raise SkillLoadError(f"Cannot load the skill library '{package}': {type(exc).__name__}: {exc}") from None
        names = [c.__name__ for c in classes]
        if self._verbose:
            log.info(_TAG, f"Loaded library {package}: {', '.join(names) or 'no skill classes'}")
        if not classes:
            log.warn(_TAG, f"The library '{package}' has no skill classes (SkillDescription, PrimitiveBase, SkillBase "
                           "subclasses without subclasses)")
        return names

    def add_skill(self, name):
        """Creates the implementation ``name``, registers it in the world model and returns its SkillHolder.

        Returns None (with a warning) when its ``onInit`` refused to load.

        Raises:
            SkillLoadError: no loaded library has that implementation, or it fails to initialise.
        """
        if name in self._skills:
            return self._skills[name]
        try:
            instance = self._instanciator.add_instance(name)
        except KeyError as exc:
            text = exc.args[0] if exc.args else str(exc)
            raise SkillLoadError(f"Cannot add the skill '{name}': {text}. Check skill_list (implementation class "
                                 "names, e.g. 'wait') and libraries_list (the packages that define them).") from None
        except Exception as exc:
            raise SkillLoadError(f"Cannot add the skill '{name}': its initialisation raised "
                                 f"{type(exc).__name__}: {exc}") from None
        if instance is None:
            log.warn(_TAG, f"The skill '{name}' refused to load (onInit returned False)")
            return None
        self._define_class(instance)
        element = instance.toElement()
        element.addRelation(self._robot.id, "skiros:hasSkill", SELF)
        try:
            self._wmi.add_element(element)
        except Exception as exc:
            raise SkillLoadError(f"Cannot register the skill '{name}' in the world model: {exc}") from None
        self._skill_elements[instance.label] = element.id
        holder = SkillHolder(self._node_name, instance.type, instance.label, copy_params(instance.params))
        self._skills[instance.label] = holder
        if self._verbose:
            log.info(_TAG, f"Added skill {instance.type}:{instance.label} ({element.id})")
        return holder

    add_primitive = add_skill

    def _define_class(self, instance):
        """Adds ``skiros:Skill > skiros:<Package> > skiros:<Module> > <type>`` to the ontology when missing."""
        stype = instance.type
        if stype in self._known_classes:
            return
        wmi = self._wmi
        if not self._has_parent_class(stype):
            description = instance.description
            module = type(description if description is not None else instance).__module__
            parent = "skiros:Skill"
            for part in module.split("."):
                cls = "skiros:" + camelize(part)
                if cls not in self._known_classes:
                    if not self._has_parent_class(cls):
                        wmi.add_class(cls, parent)
                    self._known_classes.add(cls)
                parent = cls
            wmi.add_class(stype, parent)
        self._known_classes.add(stype)

    def _has_parent_class(self, cls):
        """True if the ontology has ``cls rdfs:subClassOf`` something (one cheap query)."""
        query = getattr(self._wmi, "query_ontology", None)
        if query is None or not hasattr(self._wmi, "add_prefix"):
            return self._wmi.get_super_class(cls) is not None
        term = self._wmi.add_prefix(cls)
        return bool(query(f"SELECT ?x WHERE {{ {term} rdfs:subClassOf ?x . FILTER(?x != {term}) }} LIMIT 1"))

    def get_skill(self, name):
        """The SkillHolder of an implementation label, or None."""
        return self._skills.get(name)

    # --- tasks ----------------------------------------------------------------------------------
    def _blackboard(self):
        robot = copy.deepcopy(self._robot)
        return ParamHandler({"Robot": Param("Robot", "The robot of this skill manager", robot, ParamTypes.Inferred)})

    def _make_node(self, holder):
        stype = holder.type
        name = holder.name or ""
        if not stype:
            known = self._skills.get(name)
            if known is None:
                raise CommandError(f"the skill '{name}' has no type and is not a skill of {self._node_name} "
                                   f"({', '.join(self._skills) or 'none'})")
            stype = known.type
        stype = normalise_skill_type(stype)
        if name and not self._instanciator.has_plugin(name):
            raise CommandError(f"no implementation '{name}' is loaded (skills: {', '.join(self._skills) or 'none'})")
        try:
            node = SkillWrapper(stype, name, self._instanciator)
        except KeyError as exc:
            raise CommandError(exc.args[0] if exc.args else str(exc)) from None
        if name and self._instanciator.get_instance(name) is not None:
            if self._instanciator.get_instance(name).type != stype:
                raise CommandError(f"'{name}' implements {self._instanciator.get_instance(name).type}, not {stype}")
        extra = {}
        own = node.params
        impl = self._skills.get(name)
        for key, param in holder.ph.items():
            mine = own._params.get(key)
            if mine is None:
                if impl is not None and key in impl.ph:
                    _refuse_non_finite(param, f"{stype}:{name}")
                    extra[key] = param  # a param the implementation adds (modifyDescription): via the blackboard
                    continue
                raise CommandError(f"'{key}' is not a parameter of {stype}:{name} (parameters: {', '.join(own.keys())})")
            if param.values and not all(mine.dataTypeIs(v) for v in param.values):
                raise CommandError(f"parameter '{key}' of {stype}:{name} takes {utils.type2str(mine.dataType())}, got "
                                   f"{utils.type2str(param.dataType())} {param.values!r}")
            if not param.values and param.dataType() is not mine.dataType() and not mine.dataTypeIs(param.dataType()):
                raise CommandError(f"parameter '{key}' of {stype}:{name} takes {utils.type2str(mine.dataType())}, got "
                                   f"{utils.type2str(param.dataType())}")
            _refuse_non_finite(param, f"{stype}:{name}")
            mine.makeDefault(list(param.values))
        for child in holder.children:
            node.addChild(self._make_node(child))
        return node, extra

    def add_task(self, skills, author="", start=False):
        """Creates a task from a list of SkillHolders (children of a new Root, run in sequence).

        Params of the holders become the defaults of the nodes (so the blackboard does not override them);
        missing ones keep the description's defaults. The task is paused until :meth:`execute_task`
        (unless ``start``).

        Returns:
            int: the task id.

        Raises:
            CommandError: no skills, an unknown skill or parameter, a value of the wrong type.
        """
        if self._shutdown:
            raise CommandError("the skill manager is shutting down")
        if not skills:
            raise CommandError("no skills to start")
        root = Root("root", self._wmi)
        blackboard = self._blackboard()
        for holder in skills:
            node, extra = self._make_node(holder)
            root.addChild(node)
            for key, param in extra.items():
                blackboard[key] = param
        task = Task(root, self._wmi, self._instanciator, blackboard)
        task.blocked_after = self._ticker.deadline
        if not start:
            task.pause()
        entry = _TaskEntry(task, author)
        with self._lock:
            self._recent.pop(task.id, None)
            self._tasks[task.id] = entry
        if start:
            self._ticker.wake()
        return task.id

    def _entry(self, task_id):
        with self._lock:
            entry = self._tasks.get(task_id)
        if entry is None:
            raise CommandError(f"no task {task_id} (tasks: {', '.join(map(str, self._tasks)) or 'none'})")
        return entry

    def _select(self, task_id):
        if task_id is None or task_id == -1:
            with self._lock:
                return list(self._tasks.values())
        return [self._entry(task_id)]

    def execute_task(self, task_id, sim=False, track_params=None):
        """Starts (or resumes) a task. ``sim`` and ``track_params`` are accepted for the original's signature.

        Raises:
            CommandError: no such task.
        """
        if sim:
            raise CommandError("simulated execution is not supported")
        entry = self._entry(task_id)
        entry.task.resume()
        entry.urgent = True
        self._ticker.wake()
        return task_id

    def start(self, skills, author="", task_id=-1):
        """``~command start``: a new task from ``skills`` (task_id -1), else resume the task. Returns its id."""
        if task_id == -1:
            return self.add_task(skills, author, start=True)
        return self.execute_task(task_id)

    def pause(self, task_id=-1):
        """Stops ticking a task (-1: all), keeping its state. Returns the ids acted on."""
        entries = self._select(task_id)
        for e in entries:
            e.task.pause()
        return [e.task.id for e in entries]

    def tick_once(self, task_id=-1, skills=None, author=""):
        """Ticks a task exactly once more and pauses it; with ``skills``, a new task gets its first tick.

        Returns:
            list[int]: the ids acted on.
        """
        if skills:
            tid = self.add_task(skills, author)
            entries = [self._entry(tid)]
        else:
            entries = self._select(task_id)
        for e in entries:
            e.task.tick_once()
            e.urgent = True
        self._ticker.wake()
        return [e.task.id for e in entries]

    def preempt_task(self, task_id=-1, wait=PREEMPT_WAIT):
        """Preempts a task (-1: all): every running skill gets onPreempt and onEnd; the task ends with Failure.

        Blocks until the preempted tasks ended (at most ``wait`` seconds). A task whose tick is blocked in a skill
        is interrupted (``Task.interrupt``: the skill gets TaskInterrupted at its next Python instruction, then
        onPreempt and onEnd); one whose tick still has not returned after ``wait`` is abandoned: it is reported
        ended (Failure) and forgotten, and its thread is left to the skill. Returns the ids acted on.
        """
        entries = self._select(task_id)
        for e in entries:
            e.task.preempt()
            e.urgent = True
        self._ticker.wake()
        deadline = time.monotonic() + wait
        pending = list(entries)
        while pending:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            for e in pending:
                if e.task.busy_for() > self._ticker.deadline:
                    e.task.interrupt()
            pending[0].done.wait(min(0.05, remaining))
            pending = [e for e in pending if not e.done.is_set()]
        for e in pending:
            if not self._abandon(e, wait):
                log.warn(_TAG, f"task {e.task.id} did not end within {wait} s of its preemption")
        return [e.task.id for e in entries]

    def _abandon(self, entry, waited):
        """Gives up on a preempted task whose tick does not return. False if its tick returned meanwhile."""
        task = entry.task
        with self._lock:
            if not entry.busy or entry.abandoned:
                return False
            activity = task.activity() or "its tick"
            message = (f"Preempted, but {activity} did not return within {waited:g} s ({task.busy_for():.1f} s "
                       "blocked): the task is abandoned. Its thread is left to the skill (Python cannot stop a "
                       "thread); if the skill returns, onPreempt and onEnd run then")
            entry.abandoned = True
            task.abandon(message)
            self._tasks.pop(task.id, None)
            self._recent[task.id] = entry
        log.error(_TAG, f"task {task.id}: {message}")
        self._notify_progress(task)
        entry.done.set()
        return True

    preempt = preempt_task

    def wait_task(self, task_id, timeout=None):
        """Waits until a task ends (or ended recently); returns its final state (None on timeout).

        Raises:
            CommandError: no such task.
        """
        with self._lock:
            entry = self._tasks.get(task_id) or self._recent.get(task_id)
        if entry is None:
            raise CommandError(f"no task {task_id}")
        if not entry.done.wait(timeout):
            return None
        return State.Failure if entry.abandoned or entry.error else entry.task.state

    def print_task(self, task_id):
        """The task's tree as text."""
        return self._entry(task_id).task.print_tree()

    def clear_tasks(self):
        """Preempts and forgets every task."""
        self.preempt_task(-1)
        with self._lock:
            self._tasks.clear()

    # --- observers ------------------------------------------------------------------------------
    def observe_task_progress(self, callback):
        """``callback(task)`` after each tick of a task (the final one included), and once a second for a paused
        task, on the ticker thread."""
        self._progress_observers.append(callback)

    def observe_tick(self, callback):
        """``callback()`` after each tick loop over all tasks, on the ticker thread."""
        self._tick_observers.append(callback)

    # --- ticking (the ticker thread) ------------------------------------------------------------
    def _notify_progress(self, task):
        for cb in self._progress_observers:
            try:
                cb(task)
            except BaseException as exc:  # noqa: BLE001 - an observer must not stop the ticking
                log.error(_TAG, f"progress observer raised {type(exc).__name__}: {exc}")

    def _tick_entry(self, entry, thread):
        """One tick of one task on ``thread`` (a TickerThread); its progress; its end."""
        task = entry.task
        entry.urgent = False
        before = task.ticks
        entry.busy = True
        thread.begin(entry)
        try:
            try:
                state = task.tick()
            except BaseException as exc:  # noqa: BLE001 - the engine isolates skills; the last line of defence
                log.error(_TAG, f"task {task.id}: the tick raised {type(exc).__name__}: {exc}")
                entry.error = f"{type(exc).__name__}: {exc}"
                task.end_with_error(f"the tick raised {entry.error}")
                state = State.Failure
        finally:
            with self._lock:
                entry.busy = False
                abandoned = entry.abandoned
            detached = thread.end()
        if abandoned:
            task.preempt_now()
            self._release(task)
            log.warn(_TAG, f"task {task.id}: the abandoned tick returned; its tree is preempted")
            return
        finished = state in (State.Success, State.Failure) or entry.error is not None
        now = time.monotonic()
        if task.ticks != before or finished or detached or now - entry.published >= HEARTBEAT:
            entry.published = now
            self._notify_progress(task)
        if finished:
            with self._lock:
                self._tasks.pop(task.id, None)
                self._recent[task.id] = entry
                while len(self._recent) > 100:
                    self._recent.pop(next(iter(self._recent)))
            self._release(task)
            entry.done.set()
            log.info(_TAG, f"task {task.id} ended: {state.name} {task.message[:300]}".rstrip())

    def _heartbeat_blocked(self, entry):
        """The progress of a task blocked on another thread, once a second (it says that it is blocked)."""
        now = time.monotonic()
        if now - entry.published >= HEARTBEAT:
            entry.published = now
            self._notify_progress(entry.task)

    def _tick_loop(self, thread):
        with self._lock:
            entries = list(self._tasks.values())
        for entry in entries:
            if entry.busy:
                self._heartbeat_blocked(entry)
                continue
            self._tick_entry(entry, thread)
            if thread.detached:
                return  # this thread stays with the blocked task; a new one ticks the others
        for cb in self._tick_observers:
            try:
                cb()
            except BaseException as exc:  # noqa: BLE001 - an observer must not stop the ticking
                log.error(_TAG, f"tick observer raised {type(exc).__name__}: {exc}")

    def _tick_urgent(self, thread):
        with self._lock:
            entries = [e for e in self._tasks.values() if e.urgent and not e.busy]
        for entry in entries:
            self._tick_entry(entry, thread)
            if thread.detached:
                return

    def _on_detached(self, entry, took, thread):
        """The ticker left ``thread`` to a task whose tick overran the deadline (the supervisor's thread)."""
        task = entry.task
        log.warn(_TAG, f"task {task.id} is blocked: its tick has run {took:.2f} s (tick deadline "
                       f"{self._ticker.deadline:g} s) in {task.activity() or 'the tree'}; the other tasks go on "
                       f"without it (its thread {thread.name} waits for it)")
        entry.published = 0.0  # its next heartbeat reports it blocked at once

    def _release(self, task):
        """Gives the node ids of a finished task back (the progress messages carry ids as int16). The task id
        (the root's) is given back only after RELEASE_DELAY more tasks ended, so that clients do not confuse a
        new task with a recent one."""
        for node in task.nodes():
            if node is not task.root:
                SkillCore.gen_id.removeId(node.id)
        self._ended_ids.append(task.id)
        while len(self._ended_ids) > RELEASE_DELAY:
            SkillCore.gen_id.removeId(self._ended_ids.popleft())

    # --- shutdown -------------------------------------------------------------------------------
    def shutdown(self, remove_skills=True):
        """Preempts every task, stops the ticker and removes this manager's skills from the world model."""
        if self._shutdown:
            return
        self._shutdown = True
        if self.has_tasks() and self._ticker.alive():
            self.preempt_task(-1, wait=3.0)
        self._ticker.stop()
        if remove_skills:
            if hasattr(self._wmi, "wait_timeout"):
                self._wmi.wait_timeout = 0.5  # the world model may be shutting down too (roslaunch)
            for label, eid in list(self._skill_elements.items()):
                if not self._remove_element(eid, f"skill {label}"):
                    log.warn(_TAG, "the world model is not reachable: the skills stay registered (they are removed "
                                   "when this manager starts again)")
                    break
            self._skill_elements.clear()
        log.info(_TAG, f"{self._node_name}: shut down")


# ================================================================================================
# ROS node
# ================================================================================================
def _param_list(name):
    """A list rosparam (also accepts a single name or a YAML/comma list in a string)."""
    import rospy
    import yaml

    value = rospy.get_param(name, [])
    if isinstance(value, str):
        text = value.strip()
        if not text:
            return []
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError:
            value = [v.strip() for v in text.strip("[]").split(",")]
        if isinstance(value, str):
            value = [v.strip() for v in value.split(",")]
    if not isinstance(value, (list, tuple)):
        value = [value]
    return [str(v) for v in value if v is not None and str(v)]


def _positive_param(name, default, unit):
    """A rosparam that must be a finite number > 0."""
    import rospy

    try:
        return positive_number(rospy.get_param(name, default), name, unit)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None


class SkillManagerNode:
    """The ROS side of a SkillManager: services, topics, parameters and discovery (see the module doc).

    Args:
        stop: an Event set when the node is asked to stop (ends the wait for the world model early).
    """

    def __init__(self, stop=None):
        import rospy
        from std_msgs.msg import Bool, Empty

        import skiros2_msgs.msg as msgs
        import skiros2_msgs.srv as srvs
        from skiros2_world_model.ros.world_model_interface import WmException

        from .discovery_interface import DiscoverableNode

        self._rospy = rospy
        self._msgs = msgs
        self._stop = stop if stop is not None else threading.Event()
        self.name = rospy.get_name()
        prefix = rospy.get_param("~prefix", "")
        verbose = rospy.get_param("~verbose", True)
        if verbose:
            log.set_level("debug")
        rate = _positive_param("~tick_rate", DEFAULT_TICK_RATE, "Hz")
        deadline = _positive_param("~tick_deadline", DEFAULT_TICK_DEADLINE, "s")
        base = self.name.rsplit("/", 1)[-1]
        full_name = f"{prefix or 'skiros'}:{base}"
        wmi = self._connect(float(rospy.get_param("~wm_timeout", 60.0)), full_name, WmException)
        self.manager = SkillManager(prefix, full_name, verbose, wmi=wmi, node_name=self.name, tick_rate=rate,
                                    tick_deadline=deadline)
        self.failed = []
        for package in _param_list("~libraries_list"):
            try:
                self.manager.load_skills(package)
            except SkillLoadError as exc:
                self.failed.append(package)
                log.error(_TAG, str(exc))
        for name in _param_list("~primitive_list") + _param_list("~skill_list"):
            try:
                self.manager.add_skill(name)
            except SkillLoadError as exc:
                self.failed.append(name)
                log.error(_TAG, str(exc))
        self._debug = False
        self._encoder = ProgressEncoder(self.name)
        self._monitor_pub = rospy.Publisher("~monitor", msgs.TreeProgress, queue_size=20)
        self._tick_pub = rospy.Publisher("~tick_rate", Empty, queue_size=20)
        self._empty = Empty()
        self._debug_sub = rospy.Subscriber("~set_debug", Bool, self._on_set_debug)
        self.manager.observe_task_progress(self._publish_progress)
        self.manager.observe_tick(self._publish_tick)
        self._command_srv = rospy.Service("~command", srvs.SkillCommand, self._on_command)
        self._get_skills_srv = rospy.Service("~get_skills", srvs.ResourceGetDescriptions, self._on_get_skills)
        self._discovery = DiscoverableNode()
        self._discovery.init_discovery("skill_managers", self.name)
        skills = ", ".join(self.manager.skills) or "none"
        problems = f"; NOT loaded: {', '.join(self.failed)} (see the errors above)" if self.failed else ""
        log.info(_TAG, f"{self.name} ready ({rate:g} Hz), robot {self.manager.robot.id}, skills: {skills}{problems}")

    def _connect(self, timeout, author, wm_exception):
        from skiros2_world_model.ros.world_model_interface import WorldModelInterface

        deadline = time.monotonic() + timeout
        while True:
            try:
                return WorldModelInterface(author, make_cache=True, wait_timeout=min(5.0, max(timeout, 0.1)))
            except wm_exception as exc:
                if time.monotonic() >= deadline or self._rospy.is_shutdown() or self._stop.is_set():
                    raise
                log.warn(_TAG, f"waiting for the world model: {exc}")

    # --- topics ---------------------------------------------------------------------------------
    def _on_set_debug(self, msg):
        debug, changed = bool(msg.data), bool(msg.data) != self._debug
        self._debug = debug   # before the log line: who reads it may rely on the new mode
        if changed:
            log.info(_TAG, "debug on: progress messages carry the parameters of every node" if debug else
                     "debug off")

    def _publish_tick(self):
        try:
            self._tick_pub.publish(self._empty)
        except self._rospy.ROSException:
            pass

    def _publish_progress(self, task):
        pub = self._monitor_pub
        if pub.get_num_connections() == 0:
            return
        try:
            if self._debug:
                pub.publish(tree_progress(task, self.name, with_params=True))
            else:
                pub.publish(self._encoder.message(task))
        except self._rospy.ROSException:
            pass

    # --- services -------------------------------------------------------------------------------
    def _on_get_skills(self, _req):
        import skiros2_msgs.srv as srvs

        return srvs.ResourceGetDescriptionsResponse(list=[h.toMsg() for h in self.manager.skills.values()])

    def _on_command(self, req):
        import skiros2_msgs.srv as srvs

        Request = srvs.SkillCommandRequest
        action = req.action
        author = req.author or "unknown"
        try:
            if action == Request.START:
                if req.execution_id == -1:
                    holders = self._holders(req.skills)
                    tid = self.manager.add_task(holders, author, start=True)
                else:
                    tid = self.manager.execute_task(req.execution_id)
                log.info(_TAG, f"~command start from {author}: task {tid}")
                return srvs.SkillCommandResponse(ok=True, execution_id=i16(tid))
            if action == Request.PAUSE:
                self.manager.pause(req.execution_id)
                return srvs.SkillCommandResponse(ok=True, execution_id=req.execution_id)
            if action == Request.PREEMPT:
                self.manager.preempt_task(req.execution_id)
                log.info(_TAG, f"~command preempt from {author}: task {req.execution_id}")
                return srvs.SkillCommandResponse(ok=True, execution_id=req.execution_id)
            if action == Request.TICK_ONCE:
                holders = self._holders(req.skills) if req.skills and req.execution_id == -1 else None
                ids = self.manager.tick_once(req.execution_id, holders, author)
                tid = ids[0] if holders else req.execution_id
                return srvs.SkillCommandResponse(ok=True, execution_id=i16(tid))
            log.error(_TAG, f"~command from {author}: unknown action '{action}' (use start, pause, preempt or "
                            "tick_once)")
        except CommandError as exc:
            log.error(_TAG, f"~command {action} from {author} refused: {exc}")
        except Exception as exc:  # a bug must not take the service down
            import traceback

            log.error(_TAG, f"~command {action} from {author} failed: {type(exc).__name__}: {exc}\n"
                            f"{traceback.format_exc()}")
        return srvs.SkillCommandResponse(ok=False, execution_id=-1)

    def _holders(self, descriptions):
        holders = []
        for d in descriptions:
            try:
                params = utils.deserializeParamMap(d.params)
            except DeserializationError as exc:
                raise CommandError(f"skill {d.type}:{d.name}: malformed param JSON: {exc}") from None
            holders.append(SkillHolder(self.name, d.type, d.name, params))
        return holders

    # --- shutdown -------------------------------------------------------------------------------
    def shutdown(self):
        self._discovery.shutdown_discovery()
        self.manager.shutdown()


def main(argv=None):
    """Entry point of ``skill_manager_node``: runs until SIGINT/SIGTERM, then removes its skills and exits."""
    from skiros2_common.ros.node_main import run_node
    from skiros2_world_model.ros.world_model_interface import WmException

    return run_node("skill_mgr", SkillManagerNode, argv, expected=(WmException, ParameterError), tag=_TAG)
