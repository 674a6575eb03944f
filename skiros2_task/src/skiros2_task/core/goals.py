"""Parsing of the goal strings of ``AssignTask`` (reference §6.2), without the world model.

A goal string holds comma-separated parts (commas inside parentheses do not split). A part is:

- ``(pred a b)`` a binary fact, ``(pred a)`` a unary one (``a``, ``b`` world-model ids);
- ``(not (pred a b))`` the fact must be false;
- ``(and <part> ...)`` several parts;
- ``(forall (?x - Type) (pred a ?x))`` (also ``(?x ?y - Type)``, ``(?x - A ?y - B)``, a ``not`` or ``and``
  body): the body for every world-model instance of the types.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from skiros2_task.core.budget import MAX_GOAL_DEPTH, MAX_GOAL_TEXT

__all__ = ["Forall", "GoalError", "GoalFact", "parse_goals"]

_TOKEN = re.compile(r"\(|\)|[^\s()]+")


class GoalError(ValueError):
    """A goal that cannot be parsed or planned for; the message names the goal."""


@dataclass(frozen=True)
class GoalFact:
    """A fact of the goal: predicate name, arguments (ids or ``?variables``), desired truth."""

    predicate: str
    args: tuple[str, ...]
    positive: bool = True


@dataclass(frozen=True)
class Forall:
    """``forall`` over typed variables: ``variables`` is ``((name, type), ...)``; ``body`` a tuple of goals."""

    variables: tuple[tuple[str, str], ...]
    body: tuple


def _split_parts(text):
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth < 0:
                raise GoalError(f"goal '{_short(text.strip())}': unbalanced ')'")
        elif ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    if depth != 0:
        raise GoalError(f"goal '{_short(text.strip())}': unbalanced '(' (missing ')')")
    parts.append(text[start:])
    return [p.strip() for p in parts if p.strip()]


def _read(tokens, part):
    """The s-expression (nested lists of words) of a part's tokens; no recursion, so no depth limit of Python's.

    Raises:
        GoalError: unbalanced parentheses, text after the closing one, nesting deeper than ``MAX_GOAL_DEPTH``.
    """
    if not tokens:
        raise GoalError(f"goal '{part}': unexpected end")
    if tokens[0] != "(":
        if tokens[0] == ")":
            raise GoalError(f"goal '{part}': unexpected ')'")
        return tokens[0]
    stack = [[]]
    for i in range(1, len(tokens)):
        tok = tokens[i]
        if tok == "(":
            if len(stack) >= MAX_GOAL_DEPTH:
                raise GoalError(f"goal '{_short(part)}': nested deeper than {MAX_GOAL_DEPTH} parentheses")
            stack.append([])
        elif tok == ")":
            done = stack.pop()
            if not stack:
                if i + 1 < len(tokens):
                    raise GoalError(f"goal '{_short(part)}': text after the closing ')' (separate goals with ',')")
                return done
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    raise GoalError(f"goal '{_short(part)}': missing ')'")


def _short(text, limit=200):
    """``text``, cut for an error message."""
    return text if len(text) <= limit else text[:limit] + f"... ({len(text)} characters)"


def _variables(spec, part):
    if not isinstance(spec, list) or not spec:
        raise GoalError(f"goal '{part}': forall needs a variable list such as (?x - skiros:Product)")
    out, pending, i = [], [], 0
    while i < len(spec):
        tok = spec[i]
        if not isinstance(tok, str):
            raise GoalError(f"goal '{part}': unexpected list in the forall variables")
        if tok == "-":
            if i + 1 >= len(spec) or not isinstance(spec[i + 1], str) or not pending:
                raise GoalError(f"goal '{part}': a forall variable list reads '?x - Type'")
            out.extend((v, spec[i + 1]) for v in pending)
            pending = []
            i += 2
            continue
        if not tok.startswith("?") or len(tok) < 2:
            raise GoalError(f"goal '{part}': forall variable '{tok}' must start with '?'")
        pending.append(tok)
        i += 1
    if pending:
        raise GoalError(f"goal '{part}': forall variables {' '.join(pending)} have no type ('?x - Type')")
    return tuple(out)


def _goal(expr, part, bound):
    if isinstance(expr, str):
        raise GoalError(f"goal '{part}': '{expr}' is not a fact; write (predicate subject [object])")
    if not expr:
        raise GoalError(f"goal '{part}': empty parentheses")
    head = expr[0]
    if not isinstance(head, str):
        raise GoalError(f"goal '{part}': a fact starts with a predicate name, not with a list")
    key = head.lower()
    if key == "not":
        if len(expr) != 2:
            raise GoalError(f"goal '{part}': not takes one fact")
        inner = _goal(expr[1], part, bound)
        if len(inner) != 1 or not isinstance(inner[0], GoalFact):
            raise GoalError(f"goal '{part}': not applies to a single fact (pred a [b]) only")
        fact = inner[0]
        return (GoalFact(fact.predicate, fact.args, not fact.positive),)
    if key == "and":
        return tuple(g for sub in expr[1:] for g in _goal(sub, part, bound))
    if key == "forall":
        if len(expr) != 3:
            raise GoalError(f"goal '{part}': forall reads (forall (?x - Type) (fact))")
        variables = _variables(expr[1], part)
        names = [v for v, _ in variables]
        if len(set(names)) != len(names):
            raise GoalError(f"goal '{part}': a forall variable appears twice")
        return (Forall(variables, _goal(expr[2], part, bound | set(names))),)
    if key in ("or", "exists", "imply", "when"):
        raise GoalError(f"goal '{part}': '{head}' is not supported (use facts, not, and, forall)")
    args = expr[1:]
    if not 1 <= len(args) <= 2 or not all(isinstance(a, str) for a in args):
        raise GoalError(f"goal '{part}': a fact is (predicate subject) or (predicate subject object), "
                        f"got {len(args)} argument(s)")
    for a in args:
        if a.startswith("?") and a not in bound:
            raise GoalError(f"goal '{part}': variable {a} is not bound by a forall")
    return (GoalFact(head, tuple(args)),)


def _count_facts(goals):
    """The facts of parsed goals before expansion (a forall body counts once)."""
    n = 0
    for g in goals:
        n += _count_facts(g.body) if isinstance(g, Forall) else 1
    return n


def parse_goals(goals, budget=None) -> list:
    """The goals of a goal string (or a list of them) as :class:`GoalFact` and :class:`Forall` items.

    Args:
        goals: a goal text or a list of them.
        budget: a :class:`skiros2_task.core.budget.Budget`; each parsed fact counts towards it.

    Raises:
        GoalError: malformed text (unbalanced parentheses, wrong arity, unsupported connective, unbound
            variable, more than ``MAX_GOAL_TEXT`` characters, nesting deeper than ``MAX_GOAL_DEPTH``), with the
            offending part in the message.
        BudgetExceeded, Cancelled: past the budget (see :mod:`skiros2_task.core.budget`).
    """
    texts = [goals] if isinstance(goals, str) else list(goals)
    size = sum(len(t) for t in texts)
    if size > MAX_GOAL_TEXT:
        raise GoalError(f"the goal text has {size} characters, more than the limit of {MAX_GOAL_TEXT}")
    result = []
    for text in texts:
        for part in _split_parts(text):
            label = _short(part)
            if not part.startswith("("):
                raise GoalError(f"goal '{label}' is not a fact; write (predicate subject [object])")
            expr = _read(_TOKEN.findall(part), label)
            parsed = _goal(expr, label, set())
            if budget is not None:
                budget.count(_count_facts(parsed), "goal facts")
            result.extend(parsed)
    if not result:
        raise GoalError("no goal given")
    return result
