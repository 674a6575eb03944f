"""The execution engine: skill nodes as py_trees behaviours, and the phases that run a skill.

Every node of a SkiROS tree (SkillWrapper, Skill, Root) is realised by one :class:`SkillBehaviour`. A primitive
is a leaf; a compound node owns the py_trees subtree of its processor (``processor.build``) as its single child
and overrides ``tick()`` -- as py_trees composites do -- so that the node's own phases wrap its children:

.. code-block:: text

    tick(node):
        if not running: start phase            (failure ends the node here)
        if node has a processor subtree:
            hold check                         (a false hold condition preempts the subtree: Failure, -2)
            tick the subtree; still running -> Running
            node state <- the subtree's result
        else:                                   (a primitive, or a compound without children)
            hold check                         (primitives included, every tick)
        tick phase: the node's own execute, post conditions on Success, merge into the blackboard

Start phase (:meth:`TaskContext.start`), in order: instance assignment (a free instance of the implementation,
``Skill X is not available.`` with code -404 when there is none), ``reset``, blackboard values, ``syncParams``,
grounding and pre conditions -- when they fail and the node accepts any implementation, the next implementation
is tried --, ``expand`` of compound implementations, ``onStart``; a Running node locks its ``Lock`` elements and
merges its parameters into the blackboard.

Preemption is py_trees' ``stop(INVALID)`` of a running subtree: children first, then the node, each running skill
exactly once (``onPreempt`` then ``onEnd``). An exception in a skill -- any ``BaseException``: ``SystemExit``,
``KeyboardInterrupt``, ``GeneratorExit`` and the like included -- fails that node with the message and the
traceback (codes -404 start, -405 tick, -406 preempt); ``onEnd`` is called and the engine goes on. Two exceptions
leave the engine after that clean-up: :class:`TaskInterrupted` (the skill manager interrupts the thread of a blocked
task it preempts) and a ``KeyboardInterrupt`` on the main thread (Ctrl-C of a script that ticks a task itself).

All state of a task (blackboard, failures) lives in its :class:`TaskContext`; nothing is shared between tasks but
the instanciator's skill instances, of which a running one is never handed to a second node.
"""

from __future__ import annotations

import threading
import time
import traceback

from py_trees import behaviour as _behaviour
from py_trees.common import Status

import skiros2_common.tools.logger as log
from skiros2_common.core.abstract_skill import ParamOptions, State
from skiros2_common.core.params import ParamHandler
from skiros2_common.core.vocabulary import STATE_PROPERTY, Progress
from skiros2_common.core.world_element import Element
from skiros2_world_model.core.errors import WorldModelError

from .blackboard import merge, read, sync_elements
from .grounding import GroundingError, ground
from .processors import NoProcessor
from .skill import SkillBase, SkillInterface, SkillWrapper

__all__ = ["SkillBehaviour", "SkillNotAvailable", "TaskContext", "TaskInterrupted"]

_TAG = "engine"
_TO_STATUS = {State.Success: Status.SUCCESS, State.Failure: Status.FAILURE, State.Running: Status.RUNNING}
_FROM_STATUS = {Status.SUCCESS: State.Success, Status.FAILURE: State.Failure, Status.RUNNING: State.Running,
                Status.INVALID: State.Failure}
_RUNNING = State.Running
_MAX_FAILURES = 50
_DUMP_LIMIT = 3000

# the progress codes of the vocabulary, under the names this module had
CODE_START_ERROR = Progress.START_EXCEPTION
CODE_TICK_ERROR = Progress.TICK_EXCEPTION
CODE_PREEMPT_ERROR = Progress.PREEMPT_EXCEPTION
CODE_PRECONDITION = Progress.PRECONDITION_FAILED
CODE_HOLD = Progress.HOLD_CONDITION_FAILED


class SkillNotAvailable(Exception):
    """No instance of the skill's implementation can be assigned."""


class TaskInterrupted(BaseException):  # noqa: N818 - not an error: the preemption of a blocked task
    """Raised asynchronously in the thread of a blocked task that is preempted (``Task.interrupt``).

    A BaseException, so that a skill's ``except Exception`` does not swallow it. The engine lets it pass up to
    ``Task.tick``, which preempts the tree.
    """


def _escapes(exc):
    """True for the exceptions that leave the engine after the node's clean-up (see the module documentation)."""
    if isinstance(exc, TaskInterrupted):
        return True
    return isinstance(exc, KeyboardInterrupt) and threading.current_thread() is threading.main_thread()


# what a task's tick is doing (TaskContext.phase), for the report of a blocked task
PHASE_START = "the start phase (reset, grounding, pre conditions)"
PHASE_ON_START = "onStart"
PHASE_HOLD = "the hold conditions"
PHASE_EXECUTE = "execute"
PHASE_PREEMPT = "onPreempt/onEnd"
PHASE_PROCESSOR = "the processor"


def _concrete(e):
    return isinstance(e, Element) and e.getIdNumber() >= 0


def _declared(node):
    """Key -> the template a wrapper's implementation declares for its Element parameters (its default)."""
    theirs = node.instance.params
    out = {}
    for ik, wk in node.key_pairs():
        default = theirs.get(ik).defaults
        if default and isinstance(default[0], Element):
            out[wk] = default[0]
    return out


def _is_compound(node):
    if isinstance(node, SkillWrapper):
        return isinstance(node.instance, SkillBase)
    return True


def _fail(node, message, code):
    """Ends ``node`` with Failure, ``message`` and progress ``code``."""
    node.progress_msg = message
    node.progress_code = code
    node.state = State.Failure


class TaskContext:
    """What the nodes of one task share: its blackboard, the world model interface, the instanciator.

    Args:
        wmi: the world model interface (see the package README for the methods the engine calls).
        instanciator: the SkillInstanciator that assigns implementation instances.
        blackboard: initial blackboard values (a ParamHandler or a dict of Params), e.g. the robot.
    """

    def __init__(self, wmi, instanciator, blackboard=None):
        self.wmi = wmi
        self.instanciator = instanciator
        if isinstance(blackboard, ParamHandler):
            self.blackboard = blackboard
        else:
            self.blackboard = ParamHandler(blackboard or {})
        self.failures = []  # [(node id, "type:label", message)] of nodes that failed with a message
        self._fetched = {}  # element id -> (element or None, time): world model reads of the current tick
        self._fetch = self.fetch if wmi is not None else None
        self.active = None  # the node the engine works on now, and in which phase (PHASE_*)
        self.phase = None
        self._locks = {}  # node id -> [(key, element id)] its ParamOptions.Lock elements, while it runs

    def activity(self):
        """What the engine is doing now, e.g. ``execute of skiros:Wait:wait`` (None between ticks)."""
        node, phase = self.active, self.phase
        if node is None or phase is None:
            return None
        return f"{phase} of {node.type}:{node.label}"

    # --- world model reads ----------------------------------------------------------------------
    def begin_tick(self):
        """Forget the world model reads of the previous tick (the top behaviour calls it at each tick)."""
        self._fetched.clear()

    def fetch(self, eid):
        """``(wmi.get_element(eid) or None, time of the read)``, read once per tick and shared by the nodes."""
        hit = self._fetched.get(eid)
        if hit is None:
            try:
                element = self.wmi.get_element(eid)
            except WorldModelError as exc:  # no such element (any more)
                log.debug(_TAG, f"get_element({eid}): {exc}")
                element = None
            hit = self._fetched[eid] = (element, time.time())
        return hit

    def forget(self, eid):
        """Drop a world model read of this tick (after the engine wrote the element)."""
        self._fetched.pop(eid, None)

    def _remember_changes(self, params, since):
        """Elements a skill changed in its tick are the freshest copies for the nodes ticked after it."""
        # hot path: per node per tick. Public accessors in the tick paths of this module cost the engine's loop
        # +4% (+3,700 of 95,551 instructions per node per tick, bench_instructions)
        fetched = self._fetched
        for param in params._params.values():
            if param._data_type is Element:
                for e in param._values:
                    if e._last_update > since and e._id:
                        fetched[e._id] = (e, e._last_update)

    # --- behaviours -----------------------------------------------------------------------------
    def behaviour_of(self, node):
        """The py_trees behaviour of ``node`` in this task (created on first use)."""
        b = node.behaviour
        if b is None or b.ctx is not self:
            b = SkillBehaviour(node, self)
        return b

    # --- reporting ------------------------------------------------------------------------------
    def record_failure(self, node, message):
        self.failures.append((node.id, f"{node.type}:{node.label}", message))
        if len(self.failures) > _MAX_FAILURES:
            del self.failures[0]

    def _dump(self):
        text = self.blackboard.printState()
        return text if len(text) <= _DUMP_LIMIT else text[:_DUMP_LIMIT] + " ..."

    def _fail_with_exception(self, node, exc, code, phase):
        if isinstance(exc, TaskInterrupted):
            message = f"Preempted while blocked in {self.phase or phase} of {node.type}:{node.label}"
            log.warn(_TAG, message)
        else:
            message = (f"Error in {phase} of {node.type}:{node.label}: {type(exc).__name__}: {exc}\n"
                       f"{traceback.format_exc()}Blackboard:\n{self._dump()}")
            log.error(_TAG, message)
        inst = getattr(node, "instance", None)
        if inst is not None:
            try:
                inst.onEnd()
            except BaseException as end_exc:  # noqa: BLE001 - any failure of a skill is the skill's
                log.error(_TAG, f"{node.type}:{node.label}: onEnd after the error raised {end_exc!r}")
            inst.state = State.Failure
        self._unlock(node)
        _fail(node, message, code)
        self.record_failure(node, message)
        return State.Failure

    # --- phases ---------------------------------------------------------------------------------
    def start(self, node):
        """The start phase of ``node``; returns its state (Running on success)."""
        self.active = node
        self.phase = PHASE_START
        try:
            if node.wmi is None:
                node.wmi = self.wmi
            if isinstance(node, SkillWrapper):
                return self._start_wrapper(node)
            return self._start_generic(node)
        except BaseException as exc:  # noqa: BLE001 - any failure of a skill fails its node, not the ticker
            state = self._fail_with_exception(node, exc, Progress.START_EXCEPTION, "start")
            if _escapes(exc):
                raise
            return state

    def _start_generic(self, node):
        node.reset()
        bb = self.blackboard
        params = node.params
        read(params, bb)
        sync_elements(params, self._fetch)
        if node.pre_conditions and node.checkPreCond():
            node.state = State.Failure
            self.record_failure(node, node.progress_msg)
            return State.Failure
        self.phase = PHASE_ON_START
        state = node.start()
        if state is _RUNNING:
            merge(bb, params)
        return state

    def _assign(self, node, ignore_list=()):
        if self.instanciator is None:
            return False
        return self.instanciator.assign_instance(node, list(ignore_list))

    def _start_wrapper(self, node):
        instanciator = self.instanciator
        if instanciator is None:
            return self._start_assigned(node)
        try:
            return self._start_assigned(node)
        finally:
            instanciator.release(node)

    def _start_assigned(self, node):
        bb = self.blackboard
        wmi = self.wmi
        inst = node.instance
        # with an instanciator the node's instance is (re)assigned: held for it during its start phase
        if inst is None or inst.state is _RUNNING or self.instanciator is not None:
            read(node.params, bb)
            if not self._assign(node):
                label = node.requested_label
                raise SkillNotAvailable(f"Skill {node.type}{':' + label if label else ''} is not available.")
        tried, failures = [], []
        while True:
            node.reset()
            params = node.params  # a new implementation may bring new parameters
            read(params, bb)
            sync_elements(params, self._fetch)
            try:
                ground(params, node.pre_conditions, wmi, f"{node.type}:{node.label}", _declared(node))
                ok = not node.checkPreCond()
                message = node.progress_msg
            except GroundingError as exc:
                ok, message = False, str(exc)
            if ok:
                break
            failures.append((node.label, message))
            if node.requested_label:
                break
            tried.append(node.label)
            if not self._assign(node, tried):
                break
            log.info(_TAG, f"{node.type}: {failures[-1][0]} cannot run ({message}); trying {node.label}")
        if not ok:
            if len(failures) > 1:
                message = "; ".join(f"{label}: {text}" for label, text in failures)
            _fail(node, message, Progress.PRECONDITION_FAILED)
            self.record_failure(node, message)
            return State.Failure
        node.expandInstance()
        self.phase = PHASE_ON_START
        state = node.start()
        if state is _RUNNING:
            self._lock(node)
            merge(bb, node.params)
        elif state is State.Failure:
            self.record_failure(node, node.progress_msg)
        return state

    def refresh(self, node):
        """Blackboard values and world model state into the node's parameters."""
        # hot path: per node per tick. Public accessors in the tick paths of this module cost the engine's loop
        # +4% (+3,700 of 95,551 instructions per node per tick, bench_instructions)
        read(node._params, self.blackboard)
        sync_elements(node._params, self._fetch)

    def hold_failure(self, node):
        """The message of the failing hold conditions of ``node``, or None when they hold."""
        # hot path: per node per tick. Public accessors in the tick paths of this module cost the engine's loop
        # +4% (+3,700 of 95,551 instructions per node per tick, bench_instructions)
        self.active = node
        self.phase = PHASE_HOLD
        try:
            if not node._hold_conditions or not node.checkHoldCond():
                return None
        except BaseException as exc:  # noqa: BLE001 - a condition's failure is the node's
            if _escapes(exc):
                raise
            return f"Error evaluating the hold conditions: {type(exc).__name__}: {exc}"
        return node._progress_msg

    def abort(self, node, message):
        """A hold condition failed: preempt the node (its subtree first, by the caller); Failure, code -2."""
        if node.state is _RUNNING:
            self.active = node
            self.phase = PHASE_PREEMPT
            try:
                node.preempt()
            except BaseException as exc:  # noqa: BLE001 - any failure of a skill is the skill's
                self._fail_with_exception(node, exc, Progress.PREEMPT_EXCEPTION, "preempt")
                if _escapes(exc) and not isinstance(exc, TaskInterrupted):
                    raise
        self._unlock(node)
        _fail(node, message, Progress.HOLD_CONDITION_FAILED)
        merge(self.blackboard, node.params)
        self.record_failure(node, message)
        return State.Failure

    def tick(self, node, refresh=True, hold=True, children_state=None):
        """The tick phase: the node's own tick, post conditions on Success, merge. Returns the node's state.

        ``children_state``: the result of a compound node's children (its state when its own execute follows them).
        """
        # hot path: per node per tick. Public accessors in the tick paths of this module cost the engine's loop
        # +4% (+3,700 of 95,551 instructions per node per tick, bench_instructions)
        self.active = node
        try:
            if refresh:
                read(node._params, self.blackboard)
                sync_elements(node._params, self._fetch)
            if hold and node._hold_conditions:
                message = self.hold_failure(node)
                if message is not None:
                    return self.abort(node, message)
            self.phase = PHASE_EXECUTE
            since = time.time()
            state = node.tick()
            if self._fetched:
                self._remember_changes(node._params, since)
            if state is not _RUNNING:  # the node ends (not per tick: public accessors)
                self._unlock(node)
                if state is not State.Success and state is not State.Failure:
                    message = f"execute returned {state.name}; expected Running, Success or Failure"
                    log.error(_TAG, f"{node.type}:{node.label}: {message}")
                    _fail(node, message, Progress.TICK_EXCEPTION)
                    self.record_failure(node, message)
                    state = State.Failure
                elif state is State.Success:
                    if node.post_conditions and node.checkPostCond():
                        node.state = State.Failure
                        self.record_failure(node, node.progress_msg)
                        state = State.Failure
                elif node.progress_code < 0 and node.progress_msg and children_state is not State.Failure:
                    self.record_failure(node, node.progress_msg)
            merge(self.blackboard, node._params)
            return state
        except TaskInterrupted:
            raise  # the task is preempted: its preemption stops this node (onPreempt, onEnd)
        except BaseException as exc:  # noqa: BLE001 - any failure of a skill fails its node, not the ticker
            state = self._fail_with_exception(node, exc, Progress.TICK_EXCEPTION, "tick")
            if _escapes(exc):
                raise
            return state

    def preempt(self, node):
        """Preempts a running node (its children were preempted before): onPreempt, then onEnd."""
        self.active = node
        self.phase = PHASE_PREEMPT
        try:
            params = node.params
            read(params, self.blackboard)
            sync_elements(params, self._fetch)
            node.preempt()
            if node.state is _RUNNING:  # a node without instance or a misbehaving onPreempt
                node.state = State.Failure
            self._unlock(node)
            merge(self.blackboard, params)
        except BaseException as exc:  # noqa: BLE001 - any failure of a skill is the skill's
            self._fail_with_exception(node, exc, Progress.PREEMPT_EXCEPTION, "preempt")
            if _escapes(exc) and not isinstance(exc, TaskInterrupted):
                raise  # a Ctrl-C of the script that ticks (the interrupt of a preempted task is done with here)

    # --- ParamOptions.Lock ----------------------------------------------------------------------
    def _write_properties(self, element):
        update = getattr(self.wmi, "update_element_properties", None)
        if update is None:
            update = self.wmi.update_element
        update(element)
        self.forget(element.id)

    def _lock(self, node):
        options = node.param_options
        if not options or self.wmi is None:
            return
        locked = []
        params = node.params
        for key, opts in options.items():
            if ParamOptions.Lock not in opts:
                continue
            param = params.get(key)
            if param is None or not param.values or not _concrete(param.values[0]):
                continue
            element = param.values[0]
            element.setProperty(STATE_PROPERTY, "Busy")
            self._write_properties(element)
            locked.append((key, element.id))
        if locked:
            self._locks[node.id] = locked
        else:
            self._locks.pop(node.id, None)

    def _unlock(self, node):
        locked = self._locks.pop(node.id, None) if self._locks else None
        if not locked:
            return
        params = node.params
        for key, eid in locked:
            try:
                param = params.get(key)
                element = None
                if param is not None:
                    element = next((e for e in param.values if isinstance(e, Element) and e.id == eid), None)
                if element is None:
                    element = self.wmi.get_element(eid)
                if element is None:
                    continue
                element.setProperty(STATE_PROPERTY, "Idle")
                self._write_properties(element)
            except WorldModelError as exc:
                log.error(_TAG, f"{node.type}:{node.label}: cannot release the lock on {eid}: {exc}")


class SkillBehaviour(_behaviour.Behaviour):
    """The py_trees behaviour of one skill tree node (see the module documentation for the tick algorithm).

    Args:
        node: the SkiROS node (SkillWrapper, Skill or Root).
        ctx: the TaskContext of the node's task.
    """

    def __init__(self, node: SkillInterface, ctx: TaskContext):
        super().__init__(name=f"{node.type}:{node.label}")
        self.node = node
        self.ctx = ctx
        self._top = None
        self._container = None
        self._built_key = None
        self._compound = False
        node.behaviour = self

    def update(self):
        return self.status

    # --- processor subtree ----------------------------------------------------------------------
    def _subtree(self):
        # hot path: per node per tick. Public accessors in the tick paths of this module cost the engine's loop
        # +4% (+3,700 of 95,551 instructions per node per tick, bench_instructions)
        node = self.node
        processor = node._children_processor
        children = node._children
        key = (processor, len(children), children[-1] if children else None)
        if key == self._built_key:
            return self._top
        ctx = self.ctx
        old_top, old_container = self._top, self._container
        if (old_top is not None and self._built_key[0] is processor
                and old_container.children == [c.behaviour for c in children[:len(old_container.children)]]):
            for child in children[len(old_container.children):]:  # appended while running: extend in place
                old_container.add_child(ctx.behaviour_of(child))
            self._built_key = key
            return old_top
        if old_top is not None:
            if old_top.status is Status.RUNNING:
                old_top.stop(Status.INVALID)
            for b in old_container.children:
                b.parent = None
            old_container.children = []
        self._top = self._container = None
        self.children = []
        if children and not isinstance(processor, NoProcessor):
            behaviours = []
            for child in children:
                b = ctx.behaviour_of(child)
                if b.parent is not None:  # moved from another node
                    b.parent = None
                behaviours.append(b)
            top, container = processor.build(processor.printType() or "children", behaviours)
            top.parent = self
            self._top, self._container = top, container
            self.children = [top]
        self._built_key = key
        return self._top

    # --- life cycle -----------------------------------------------------------------------------
    def tick(self):
        # hot path: per node per tick. Public accessors in the tick paths of this module cost the engine's loop
        # +4% (+3,700 of 95,551 instructions per node per tick, bench_instructions)
        node = self.node
        ctx = self.ctx
        if self.parent is None:  # the top of the tree: a new tick of the task
            ctx.begin_tick()
        started = False
        if self.status is not Status.RUNNING:
            state = ctx.start(node)
            if state is not _RUNNING:
                self.status = _TO_STATUS.get(state, Status.FAILURE)
                yield self
                return
            started = True
            self._compound = _is_compound(node)
        top = self._subtree() if (node._children or self._top is not None) else None
        if top is not None:
            if not started:
                ctx.refresh(node)
            if node._hold_conditions:
                message = ctx.hold_failure(node)
                if message is not None:
                    if top.status is not Status.INVALID:
                        top.stop(Status.INVALID)  # the subtree first, then the node
                    ctx.abort(node, message)
                    self.status = Status.FAILURE
                    yield self
                    return
            ctx.active = node
            ctx.phase = PHASE_PROCESSOR
            yield from top.tick()
            status = top.status
            if status is Status.RUNNING:
                self.status = Status.RUNNING
                yield self
                return
            children_state = _FROM_STATUS[status]
            node.state = children_state
            state = ctx.tick(node, refresh=True, hold=False, children_state=children_state)
        else:
            if self._compound:
                node.state = State.Success  # no children: an empty sequence succeeds
            state = ctx.tick(node, refresh=not started, hold=True)
        self.status = _TO_STATUS.get(state, Status.FAILURE)
        yield self

    def stop(self, new_status=Status.INVALID):
        if self.parent is None:
            self.ctx.begin_tick()
        if new_status is Status.INVALID:
            top = self._top
            if top is not None and top.status is not Status.INVALID:
                top.stop(Status.INVALID)  # children first
            if self.node.state is _RUNNING:
                self.ctx.preempt(self.node)
        self.status = new_status

    def tip(self):
        return self if self.status is not Status.INVALID else None
