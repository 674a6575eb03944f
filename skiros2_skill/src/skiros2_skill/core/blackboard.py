"""The blackboard rules: how parameter values flow between the nodes of one task.

A task's blackboard is a ParamHandler keyed by parameter key (after remapping). A node reads it at start and
before each of its ticks (:func:`read`) and writes all its parameters back after start and after each tick
(:func:`merge`). The rules, those of the original SkiROS2 (reference §3.8):

- A node reads the keys it has. A non-Element parameter with a default value (``addParam("N", 2, ...)`` or set
  with ``specify``) keeps its value (the *keep_default* rule); a type-only one (``addParam("Out", int, ...)``) takes
  the blackboard's. An Element parameter takes the blackboard's value when its default is abstract (no id) or
  holds the same elements.
- Merging: a key the node has a value for is written; a key the node has *no* value for is removed from the
  blackboard (so ``param.unset()`` in a skill removes the key at the next merge); a key the blackboard lacks is
  added only when the node has a value.
- Value lists are shared, not copied, between the blackboard and the nodes (as in the original): an in-place
  change (``values.pop(0)``, ``addValue``, ``setValue(v, 0)``, changing a held Element) is seen by every holder of
  the list; ``setValues``, ``unset`` and ``setDefault`` give a parameter a fresh list.

Every function touches only the node's own parameters and looks their keys up in the blackboard: it never
iterates the whole blackboard. They run for every node at every tick, so they read the private fields of ParamHandler,
Param and Element (each says so, with the measured cost of the public accessors).
"""

import copy

import skiros2_common.tools.logger as log
from skiros2_common.core.params import ParamHandler
from skiros2_common.core.world_element import Element

__all__ = ["merge", "read", "sync_elements"]


def _ids(values):
    return {e.getIdNumber() for e in values}


def read(params: ParamHandler, blackboard: ParamHandler, keep_default: bool = True):
    """Give the parameters of a node the blackboard's values of their keys.

    Args:
        params: the node's parameters (changed in place).
        blackboard: the task's blackboard.
        keep_default: apply the keep_default rule (see the module doc); False overwrites every shared key.
    """
    # hot path: per node per tick. Public accessors here (items(), dataType(), values, defaults, a sharing setter,
    # Element.id) cost the engine's loop +14%: 95,551 -> 108,806 instructions per node per tick (bench_instructions)
    board = blackboard._params
    if not board:
        return
    for key, mine in params._params.items():
        theirs = board.get(key)
        if theirs is None or theirs is mine:
            continue
        if keep_default and mine._default:
            if mine._data_type is not Element:
                continue
            if mine._default[0].getIdNumber() >= 0 and _ids(mine._default) != _ids(theirs._values):
                continue
        if mine._data_type is theirs._data_type:
            mine._values = theirs._values
        elif mine.dataTypeIs(theirs._data_type):
            mine.setValues(list(theirs._values))
        else:
            log.debug("blackboard", f"'{key}': the blackboard holds {theirs._data_type.__name__}, the skill wants "
                                    f"{mine._data_type.__name__}; not read")


def merge(blackboard: ParamHandler, params: ParamHandler):
    """Write the parameters of a node into the blackboard (see the module doc for the rules)."""
    # hot path: per node per tick. Public accessors here (items(), dataType(), values, defaults, a sharing setter,
    # Element.id) cost the engine's loop +14%: 95,551 -> 108,806 instructions per node per tick (bench_instructions)
    board = blackboard._params
    for key, theirs in params._params.items():
        mine = board.get(key)
        if theirs._values:
            if mine is None or mine._data_type is not theirs._data_type:
                board[key] = copy.copy(theirs)
            elif mine is not theirs:
                mine._values = theirs._values
        elif mine is not None:
            del board[key]


def sync_elements(params: ParamHandler, fetch):
    """Re-fetch the Element values that are in the world model; drop deleted ones ("syncParams").

    Args:
        params: the node's parameters; only its Element parameters are touched, values replaced in place (the
            lists are shared with the blackboard).
        fetch: ``fetch(id) -> (element or None, time fetched)``; the engine answers it with
            ``wmi.get_element(id)`` at most once per element per task tick (:meth:`TaskContext.fetch`). An
            element changed locally after it was fetched is newer than the fetched copy and is kept.
    """
    # hot path: per node per tick. Public accessors here (items(), dataType(), values, defaults, a sharing setter,
    # Element.id) cost the engine's loop +14%: 95,551 -> 108,806 instructions per node per tick (bench_instructions)
    if fetch is None:
        return
    for param in params._params.values():
        if param._data_type is not Element:
            continue
        values = param._values
        i = 0
        while i < len(values):
            e = values[i]
            if not e._id or e.getIdNumber() < 0:
                i += 1
                continue
            fresh, fetched_at = fetch(e._id)
            if fresh is None:
                log.debug("blackboard", f"{param.key}: {e.id} is no longer in the world model")
                del values[i]
                continue
            if fresh is not e and e._last_update <= fetched_at:
                values[i] = fresh
            i += 1
