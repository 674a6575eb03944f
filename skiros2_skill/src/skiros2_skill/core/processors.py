"""Processors: how a compound skill runs its children, realised as py_trees 2.x composites and decorators.

A processor is a small, stateless description object. A tree node holds one (``node.setProcessor(SerialStar())``);
when the node runs, the engine asks the processor to ``build`` the py_trees subtree that realises it around the
behaviours of the node's children. ``printType()`` is the original SkiROS2 symbol, published in
``SkillProgress.processor`` and used as the label of generic processor nodes (GUI icons are named after it).

Mapping (processor, symbol: py_trees realisation):

- NoProcessor, ``''``: none, the node's own ``execute`` decides (primitives)
- Serial, ``->``: ``Sequence(memory=False)``; finished children are ticked (restarted) again every tick
- SerialStar and Sequential, ``->*``: ``Sequence(memory=True)``
- Selector, ``?``: ``Selector(memory=False)``
- SelectorStar, ``?*``: ``Selector(memory=True)``
- ParallelFf, ``|ff|``: ``Parallel(SuccessOnAll(synchronise=True))``; children that succeeded are not re-ticked
- ParallelFs, ``|fs|``: ``Parallel(SuccessOnOne())``
- NoFail(p), ``NoFail(<p>)``: ``decorators.FailureIsSuccess`` around the composite of ``p``
- RetryOnFail(n), ``RetryOnFail(n)``: ``decorators.Retry(num_failures=n + 1)`` around ``Sequence(memory=True)``
- FailureIsSuccess(p), SuccessIsFailure(p), Inverter(p): the py_trees decorator of that name around ``p``,
  symbol ``Name(<p>)``
- Timeout(d, p), ``Timeout(<p>)``: ``decorators.Timeout(duration=d)`` around ``p``

The inner processor of a decorator defaults to ``SerialStar()``.
"""

from __future__ import annotations

import sys

from py_trees import behaviour as _behaviour
from py_trees import common as _common
from py_trees import composites as _composites
from py_trees import decorators as _decorators

__all__ = [
    "FailureIsSuccess",
    "Inverter",
    "NoFail",
    "NoProcessor",
    "ParallelFf",
    "ParallelFs",
    "Processor",
    "RetryOnFail",
    "Selector",
    "SelectorStar",
    "Sequential",
    "Serial",
    "SerialStar",
    "SuccessIsFailure",
    "Timeout",
]


class Processor:
    """Base of the processors: a symbol and a factory of the py_trees subtree that realises it."""

    symbol = ""

    def printType(self) -> str:
        """The original SkiROS2 symbol of the processor (e.g. ``->*``)."""
        return self.symbol

    def build(self, name: str, children: list[_behaviour.Behaviour]):
        """Build the py_trees subtree that runs ``children``.

        Args:
            name: the name given to the py_trees behaviours (for display).
            children: the behaviours of the node's children, in order.

        Returns:
            ``(top, container)``: ``top`` is the behaviour the node ticks; ``container`` is the composite that
            holds ``children`` (the same object, or a composite inside a decorator). ``(None, None)`` for a
            processor that does not run children.
        """
        raise NotImplementedError

    def __repr__(self):
        return f"{self.__class__.__name__}({self.printType()!r})"


class NoProcessor(Processor):
    """No children: the node's own ``execute`` gives the result (the processor of primitives)."""

    symbol = ""

    def build(self, name, children):
        return None, None


class Serial(Processor):
    """``->``: children in order; the first that does not succeed is the result, later running ones are preempted.

    No memory: children that already succeeded are ticked again (and so restarted) on every tick, as in the
    original (a reactive sequence).
    """

    symbol = "->"
    memory = False

    def build(self, name, children):
        composite = _composites.Sequence(name=name, memory=self.memory, children=children)
        return composite, composite


class SerialStar(Serial):
    """``->*``: a sequence with memory: children that succeeded are not ticked again until the node restarts."""

    symbol = "->*"
    memory = True


class Sequential(SerialStar):
    """Deprecated alias of SerialStar (symbol ``->*``), the default processor of compound skills and roots."""


class Selector(Processor):
    """``?``: children in order until one succeeds or runs; all failing is a failure. No memory."""

    symbol = "?"
    memory = False

    def build(self, name, children):
        composite = _composites.Selector(name=name, memory=self.memory, children=children)
        return composite, composite


class SelectorStar(Selector):
    """``?*``: a selector with memory: children that failed are not ticked again until the node restarts."""

    symbol = "?*"
    memory = True


class ParallelFf(Processor):
    """``|ff|``: all children every tick; the first failure fails (running ones are preempted); success when all
    succeeded. Children that already succeeded wait for the others and are not restarted (the original restarts
    them: a deliberate fix)."""

    symbol = "|ff|"

    def build(self, name, children):
        composite = _composites.Parallel(name=name, policy=_common.ParallelPolicy.SuccessOnAll(synchronise=True),
                                         children=children)
        return composite, composite


class ParallelFs(Processor):
    """``|fs|``: all children every tick; the first child to finish ends the node with its result (running ones
    are preempted). When, in one tick, one child succeeds and another fails, the result is Failure."""

    symbol = "|fs|"

    def build(self, name, children):
        composite = _composites.Parallel(name=name, policy=_common.ParallelPolicy.SuccessOnOne(), children=children)
        return composite, composite


class _Decorating(Processor):
    """A py_trees decorator around the composite of an inner processor (default SerialStar)."""

    decorator = None
    label = ""

    def __init__(self, processor: Processor | None = None):
        if processor is not None and not isinstance(processor, Processor):
            raise TypeError(f"{self.__class__.__name__}: the inner processor must be a Processor, got {processor!r}")
        self._processor = processor if processor is not None else SerialStar()

    @property
    def processor(self) -> Processor:
        """The inner processor."""
        return self._processor

    def printType(self):
        return f"{self.label or self.__class__.__name__}({self._processor.printType()})"

    def _decorate(self, name, inner):
        return self.decorator(name=name, child=inner)

    def build(self, name, children):
        inner, container = self._processor.build(name, children)
        if inner is None:  # a decorated NoProcessor decorates an empty sequence
            inner = container = _composites.Sequence(name=name, memory=True, children=children)
        return self._decorate(self.printType(), inner), container


class NoFail(_Decorating):
    """``NoFail(<inner>)``: running passes through; success or failure of the inner processor is a success."""

    decorator = _decorators.FailureIsSuccess


class FailureIsSuccess(_Decorating):
    """``FailureIsSuccess(<inner>)``: a failure of the inner processor is a success."""

    decorator = _decorators.FailureIsSuccess


class SuccessIsFailure(_Decorating):
    """``SuccessIsFailure(<inner>)``: a success of the inner processor is a failure."""

    decorator = _decorators.SuccessIsFailure


class Inverter(_Decorating):
    """``Inverter(<inner>)``: success and failure of the inner processor are swapped."""

    decorator = _decorators.Inverter


class Timeout(_Decorating):
    """``Timeout(<inner>)``: the inner processor fails (its running children are preempted) when it still runs
    ``duration`` seconds after the node started.

    Args:
        duration: seconds (monotonic clock).
        processor: the inner processor (default SerialStar).
    """

    def __init__(self, duration: float, processor: Processor | None = None):
        super().__init__(processor)
        self._duration = float(duration)

    @property
    def duration(self) -> float:
        return self._duration

    def _decorate(self, name, inner):
        return _decorators.Timeout(name=name, child=inner, duration=self._duration)


class RetryOnFail(Processor):
    """``RetryOnFail(n)``: a sequence with memory that restarts from its first child when a child fails, up to
    ``n`` retries (``n + 1`` attempts; ``-1``: forever), then fails. While retrying the node is Running.

    Args:
        max_retries: the number of retries after the first failure; -1 for no limit.
    """

    def __init__(self, max_retries: int = -1):
        self._max_retries = int(max_retries)

    @property
    def max_retries(self) -> int:
        return self._max_retries

    def printType(self):
        return f"RetryOnFail({self._max_retries})"

    def build(self, name, children):
        inner = _composites.Sequence(name=name, memory=True, children=children)
        attempts = sys.maxsize if self._max_retries < 0 else self._max_retries + 1
        return _decorators.Retry(name=self.printType(), child=inner, num_failures=attempts), inner
