"""A small PDDL model (STRIPS + typing) and its serialization to text that pyperplan 2.1 parses.

The model holds the world model's names (IRIs such as ``skiros:contain``, ids such as ``skiros:LargeBox-80``,
skill labels, parameter keys); :class:`NameMap` turns them into valid PDDL names when the text is written and
back when a plan is read. Every type hangs under ``thing`` (pyperplan's implicit root is ``object``, and a type
literally named ``object`` crashes its grounder).

.. code-block:: python

    domain = Domain("skiros", types={"skiros:Product": ROOT_TYPE},
                    predicates=[Predicate("skiros:contain", (("skiros:Location",), ("skiros:Product",)))],
                    actions=[Action("pick", (Parameter("Object", ("skiros:Product",)),), ...)])
    names = NameMap()
    text = domain_to_pddl(domain, names)            # names now maps both ways
    names.original("skiros_contain")               # -> "skiros:contain"
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

__all__ = [
    "ROOT_TYPE", "Action", "Domain", "Literal", "NameMap", "Parameter", "PddlError", "Predicate", "Problem",
    "domain_to_pddl", "problem_to_pddl",
]

ROOT_TYPE = "thing"
"""The root of every type of the generated domains (never ``object``: pyperplan reserves it)."""

_RESERVED = {"object", "either", "and", "or", "not", "forall", "exists", "imply", "when", "define", "domain",
             "problem", ROOT_TYPE}
_INVALID = re.compile(r"[^a-z0-9_-]")


class PddlError(ValueError):
    """A model that cannot be written as PDDL (unknown predicate, wrong arity, unknown object or type)."""


class NameMap:
    """A reversible map between original names (IRIs, ids, labels) and PDDL names.

    PDDL names are lower case (pyperplan lowercases its input), start with a letter and use only
    ``a-z 0-9 _ -``: ``skiros:LargeBox-80`` becomes ``skiros_largebox-80``. Names that would collide (same
    lower-case form, a reserved word) get a ``-2``, ``-3`` ... suffix, so the map stays one-to-one.
    """

    def __init__(self, reserved=_RESERVED):
        self._to_pddl: dict[str, str] = {}
        self._to_original: dict[str, str | None] = dict.fromkeys(reserved)

    def pddl(self, original: str) -> str:
        """The PDDL name of ``original`` (created on first use)."""
        found = self._to_pddl.get(original)
        if found is not None:
            return found
        base = _INVALID.sub("_", str(original).replace(":", "_").lower()) or "x"
        if not base[0].isalpha():
            base = "x" + base
        name, n = base, 1
        while name in self._to_original:
            n += 1
            name = f"{base}-{n}"
        self._to_pddl[original] = name
        self._to_original[name] = original
        return name

    def original(self, pddl_name: str) -> str:
        """The original name of a PDDL name (case-insensitive).

        Raises:
            KeyError: the name was not made by this map.
        """
        found = self._to_original.get(pddl_name.lower())
        if found is None:
            raise KeyError(f"'{pddl_name}' is not a PDDL name of this map")
        return found

    def __contains__(self, original):
        return original in self._to_pddl

    def __len__(self):
        return len(self._to_pddl)


@dataclass(frozen=True)
class Parameter:
    """A typed parameter: ``key`` (a skill parameter key) and its types (several = PDDL ``either``)."""

    key: str
    types: tuple[str, ...]


@dataclass(frozen=True)
class Predicate:
    """A predicate: ``name`` and the types allowed at each argument position (one tuple per argument)."""

    name: str
    arg_types: tuple[tuple[str, ...], ...]

    @property
    def arity(self) -> int:
        return len(self.arg_types)


@dataclass(frozen=True)
class Literal:
    """``(predicate arg...)``, or its negation when ``positive`` is False.

    In actions the args are parameter keys; in problems they are object names.
    """

    predicate: str
    args: tuple[str, ...]
    positive: bool = True

    def negated(self) -> Literal:
        return Literal(self.predicate, self.args, not self.positive)

    def __str__(self):
        text = "(" + " ".join((self.predicate,) + self.args) + ")"
        return text if self.positive else f"(not {text})"


@dataclass
class Action:
    """An action: ``name`` (a skill label), typed parameters, preconditions (positive and negative literals on
    parameter keys) and effects (positive literals are added, negative ones deleted)."""

    name: str
    parameters: tuple[Parameter, ...]
    preconditions: list[Literal] = field(default_factory=list)
    effects: list[Literal] = field(default_factory=list)

    @property
    def keys(self) -> list[str]:
        """The parameter keys, in the order of the PDDL parameters (and so of a plan step's arguments)."""
        return [p.key for p in self.parameters]

    def has_negative_preconditions(self) -> bool:
        return any(not lit.positive for lit in self.preconditions)


@dataclass
class Domain:
    """A typed STRIPS domain.

    Attributes:
        name: the domain name.
        types: type -> parent type (``ROOT_TYPE`` for the top level ones).
        predicates: the predicates, by name.
        actions: the actions, by name.
    """

    name: str
    types: dict[str, str] = field(default_factory=dict)
    predicates: dict[str, Predicate] = field(default_factory=dict)
    actions: dict[str, Action] = field(default_factory=dict)

    def add_predicate(self, predicate: Predicate):
        self.predicates[predicate.name] = predicate

    def add_action(self, action: Action):
        self.actions[action.name] = action

    def ancestors(self, type_name: str) -> list[str]:
        """``type_name`` and its parents up to ``ROOT_TYPE`` (included)."""
        chain, seen = [type_name], {type_name}
        while chain[-1] != ROOT_TYPE:
            parent = self.types.get(chain[-1], ROOT_TYPE)
            if parent in seen:
                raise PddlError(f"the type hierarchy has a cycle through {parent}")
            chain.append(parent)
            seen.add(parent)
        return chain

    def is_a(self, type_name: str, types) -> bool:
        """True if ``type_name`` is one of ``types`` or below one of them in the hierarchy."""
        wanted = set(types)
        return any(t in wanted for t in self.ancestors(type_name))


@dataclass
class Problem:
    """A planning problem: typed objects, the initial facts (positive ground literals) and the goal (ground
    literals, all to hold)."""

    name: str
    objects: dict[str, str] = field(default_factory=dict)
    init: list[Literal] = field(default_factory=list)
    goal: list[Literal] = field(default_factory=list)


# --- serialization ------------------------------------------------------------------------------
def _type_name(t, names):
    return ROOT_TYPE if t == ROOT_TYPE else names.pddl(t)


def _type_list(types, names: NameMap) -> str:
    if len(types) == 1:
        return _type_name(types[0], names)
    return "(either " + " ".join(_type_name(t, names) for t in types) + ")"


def _variable(key, local):
    return "?" + local.pddl(key)


def _literal_text(lit: Literal, args: list[str], names: NameMap) -> str:
    text = "(" + " ".join([names.pddl(lit.predicate)] + args) + ")"
    return text if lit.positive else f"(not {text})"


def _check_literal(lit: Literal, domain: Domain, where: str):
    pred = domain.predicates.get(lit.predicate)
    if pred is None:
        raise PddlError(f"{where}: unknown predicate {lit.predicate}")
    if pred.arity != len(lit.args):
        raise PddlError(f"{where}: {lit} has {len(lit.args)} arguments, {lit.predicate} takes {pred.arity}")


def domain_to_pddl(domain: Domain, names: NameMap) -> str:
    """The domain as PDDL text (``:strips :typing``; negative preconditions must be compiled away first, see
    :mod:`skiros2_task.core.negation`).

    Raises:
        PddlError: a negative precondition, an unknown predicate or parameter, a type outside the hierarchy.
    """
    lines = [f"(define (domain {names.pddl(domain.name)})", "  (:requirements :strips :typing)"]
    children: dict[str, list[str]] = {}
    for t, parent in domain.types.items():
        if t == ROOT_TYPE:
            continue
        if parent != ROOT_TYPE and parent not in domain.types:
            raise PddlError(f"type {t}: its parent {parent} is not a type of the domain")
        domain.ancestors(t)
        children.setdefault(parent, []).append(t)
    lines.append("  (:types")
    for parent, subs in children.items():
        lines.append("    " + " ".join(_type_name(t, names) for t in subs) + f" - {_type_name(parent, names)}")
    lines.append(f"    {ROOT_TYPE}")  # last: pyperplan gives the untyped names before a '- parent' that parent
    lines.append("  )")
    known = set(domain.types) | {ROOT_TYPE}
    lines.append("  (:predicates")
    for pred in domain.predicates.values():
        args = []
        for i, types in enumerate(pred.arg_types):
            for t in types:
                if t not in known:
                    raise PddlError(f"predicate {pred.name}: unknown type {t}")
            args.append(f"?a{i} - {_type_list(types, names)}")
        lines.append("    (" + " ".join([names.pddl(pred.name)] + args) + ")")
    lines.append("  )")
    for action in domain.actions.values():
        local = NameMap(reserved=())
        where = f"action {action.name}"
        params = []
        for p in action.parameters:
            for t in p.types:
                if t not in known:
                    raise PddlError(f"{where}: parameter {p.key}: unknown type {t}")
            params.append(f"{_variable(p.key, local)} - {_type_list(p.types, names)}")
        keys = set(action.keys)
        body = {}
        for part, literals in (("precondition", action.preconditions), ("effect", action.effects)):
            texts = []
            for lit in literals:
                _check_literal(lit, domain, where)
                if part == "precondition" and not lit.positive:
                    raise PddlError(f"{where}: negative precondition {lit}: compile negative preconditions first")
                for a in lit.args:
                    if a not in keys:
                        raise PddlError(f"{where}: {lit} uses {a}, which is not a parameter")
                texts.append(_literal_text(lit, [_variable(a, local) for a in lit.args], names))
            body[part] = "(and " + " ".join(texts) + ")"
        lines.append(f"  (:action {names.pddl(action.name)}")
        lines.append(f"    :parameters ({' '.join(params)})")
        lines.append(f"    :precondition {body['precondition']}")
        lines.append(f"    :effect {body['effect']})")
    lines.append(")")
    return "\n".join(lines) + "\n"


def problem_to_pddl(problem: Problem, domain: Domain, names: NameMap) -> str:
    """The problem as PDDL text; the goal is a conjunction of positive ground literals.

    Raises:
        PddlError: a negative goal (compile it first), an unknown object, predicate or type.
    """
    known = set(domain.types) | {ROOT_TYPE}
    lines = [f"(define (problem {names.pddl(problem.name)})", f"  (:domain {names.pddl(domain.name)})",
             "  (:objects"]
    by_type: dict[str, list[str]] = {}
    for obj, t in problem.objects.items():
        if t not in known:
            raise PddlError(f"object {obj}: unknown type {t}")
        by_type.setdefault(t, []).append(obj)
    for t, objs in by_type.items():
        lines.append("    " + " ".join(names.pddl(o) for o in objs) + f" - {_type_name(t, names)}")
    lines.append("  )")

    def ground(lit, where):
        _check_literal(lit, domain, where)
        for a in lit.args:
            if a not in problem.objects:
                raise PddlError(f"{where}: {lit} uses {a}, which is not an object of the problem")
        return _literal_text(lit, [names.pddl(a) for a in lit.args], names)

    lines.append("  (:init")
    for lit in problem.init:
        if not lit.positive:
            raise PddlError(f"init: negative fact {lit} (the initial state lists the true facts only)")
        lines.append("    " + ground(lit, "init"))
    lines.append("  )")
    goals = []
    for lit in problem.goal:
        if not lit.positive:
            raise PddlError(f"goal: negative literal {lit}: compile negative goals first")
        goals.append(ground(lit, "goal"))
    lines.append("  (:goal (and " + " ".join(goals) + "))")
    lines.append(")")
    return "\n".join(lines) + "\n"
