"""Which steps of a sequential plan may run at the same time, and the processor that runs them so.

A classical plan is a sequence. Two of its steps are independent when they belong to different robots and share
no world-model element among their arguments (the objects, locations and devices of their conditions): nothing
one does can change what the other needs, in plan order. :func:`step_dependencies` gives, for each step, the
earlier steps it must wait for: the previous step of the same robot and the last earlier step of another robot
that shares an element with it (the transitive closure of "shares an element, comes earlier" reduced to its
nearest members).

:class:`PlanOrder` is a skill-tree processor (symbol ``|plan|``): its children are the steps, and each child
starts once the children it depends on succeeded; several children run at the same time when their
dependencies allow. A failure of any child ends the node with Failure (the running children are preempted);
success when all children succeeded. Without dependencies between different robots' steps it is a parallel of
the robots' sequences; with one robot it is a sequence.

.. code-block:: python

    deps = step_dependencies([("/robot_a", {"skiros:Box-1", "skiros:Part-2"}),
                              ("/robot_b", {"skiros:Box-3", "skiros:Part-4"}),
                              ("/robot_a", {"skiros:Part-2", "skiros:Box-5"})])
    # deps == [(), (), (0,)]
    node.setProcessor(PlanOrder(deps))
"""

from __future__ import annotations

from py_trees import common as _common
from py_trees import composites as _composites

from skiros2_skill.core.processors import Processor

__all__ = ["PlanOrder", "is_sequential", "step_dependencies"]


def step_dependencies(steps):
    """The steps each step of a plan waits for.

    Args:
        steps: ``[(robot, elements), ...]`` in plan order: the robot (manager) that runs the step and the ids of
            the elements among its arguments (the robot itself may be included).

    Returns:
        ``[tuple of earlier step indices, ...]``, one per step: the previous step of the same robot, and for each
        other robot the last of its earlier steps that shares an element with this one (or with a step this
        one waits for of that robot -- its earlier steps are covered by that robot's own order).
    """
    deps = []
    last_of_robot = {}
    for i, (robot, elements) in enumerate(steps):
        mine = set(elements) - {robot}
        wait = set()
        if robot in last_of_robot:
            wait.add(last_of_robot[robot])
        for other, last in last_of_robot.items():
            if other == robot:
                continue
            for j in range(last, -1, -1):  # the latest step of that robot sharing an element
                r, es = steps[j]
                if r == other and mine & (set(es) - {r}):
                    wait.add(j)
                    break
        deps.append(tuple(sorted(wait)))
        last_of_robot[robot] = i
    return deps


def is_sequential(deps):
    """True if every step waits for the one before it (the plan runs as a plain sequence)."""
    return all(i == 0 or i - 1 in d for i, d in enumerate(deps))


class _PlanOrderComposite(_composites.Parallel):
    """A py_trees parallel that ticks a child only once the children it depends on succeeded."""

    def __init__(self, name, deps, children=None):
        super().__init__(name, policy=_common.ParallelPolicy.SuccessOnAll(synchronise=True), children=children)
        self.deps = [tuple(d) for d in deps]

    def _ready(self, index):
        deps = self.deps[index] if index < len(self.deps) else tuple(range(index))
        return all(self.children[j].status == _common.Status.SUCCESS for j in deps if j < len(self.children))

    def tick(self):
        if self.status != _common.Status.RUNNING:
            for child in self.children:
                if child.status != _common.Status.INVALID:
                    child.stop(_common.Status.INVALID)
            self.current_child = None
            self.initialise()
        if not self.children:
            self.current_child = None
            self.stop(_common.Status.SUCCESS)
            yield self
            return
        for i, child in enumerate(self.children):
            if child.status == _common.Status.SUCCESS:
                continue
            if child.status == _common.Status.RUNNING or self._ready(i):
                yield from child.tick()
        new_status = _common.Status.RUNNING
        failed = next((c for c in self.children if c.status == _common.Status.FAILURE), None)
        if failed is not None:
            self.current_child = failed
            new_status = _common.Status.FAILURE
        elif all(c.status == _common.Status.SUCCESS for c in self.children):
            self.current_child = self.children[-1]
            new_status = _common.Status.SUCCESS
        else:
            self.current_child = next((c for c in self.children if c.status == _common.Status.RUNNING), None)
        if new_status != _common.Status.RUNNING:
            self.stop(new_status)
        self.status = new_status
        yield self


class PlanOrder(Processor):
    """``|plan|``: the children are plan steps; each starts once the steps it depends on succeeded (see the module).

    Args:
        deps: for each child, the indices of the earlier children it waits for (:func:`step_dependencies`); a
            child beyond the list waits for every earlier one.
    """

    symbol = "|plan|"

    def __init__(self, deps):
        self.deps = [tuple(d) for d in deps]

    def build(self, name, children):
        composite = _PlanOrderComposite(name, self.deps, children)
        return composite, composite
