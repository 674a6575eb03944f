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
                raise GoalError(f"goal '{text.strip()}': unbalanced ')'")
        elif ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    if depth != 0:
        raise GoalError(f"goal '{text.strip()}': unbalanced '(' (missing ')')")
    parts.append(text[start:])
    return [p.strip() for p in parts if p.strip()]


def _read(tokens, part):
    """An s-expression (nested lists of words) from a token list consumed from the front."""
    if not tokens:
        raise GoalError(f"goal '{part}': unexpected end")
    tok = tokens.pop(0)
    if tok == "(":
        out = []
        while tokens and tokens[0] != ")":
            out.append(_read(tokens, part))
        if not tokens:
            raise GoalError(f"goal '{part}': missing ')'")
        tokens.pop(0)
        return out
    if tok == ")":
        raise GoalError(f"goal '{part}': unexpected ')'")
    return tok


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


def parse_goals(goals) -> list:
    """The goals of a goal string (or a list of them) as :class:`GoalFact` and :class:`Forall` items.

    Raises:
        GoalError: malformed text (unbalanced parentheses, wrong arity, unsupported connective, unbound
            variable), with the offending part in the message.
    """
    texts = [goals] if isinstance(goals, str) else list(goals)
    result = []
    for text in texts:
        for part in _split_parts(text):
            if not part.startswith("("):
                raise GoalError(f"goal '{part}' is not a fact; write (predicate subject [object])")
            tokens = _TOKEN.findall(part)
            expr = _read(tokens, part)
            if tokens:
                raise GoalError(f"goal '{part}': text after the closing ')' (separate goals with ',')")
            result.extend(_goal(expr, part, set()))
    if not result:
        raise GoalError("no goal given")
    return result
