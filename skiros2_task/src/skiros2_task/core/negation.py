"""Compilation of negative preconditions and negative goals into complement predicates (pyperplan is STRIPS).

For every predicate ``p`` that appears negated in a precondition or in the goal, a predicate ``not-p`` with the
same argument types is added. ``(not (p ?a ?b))`` in a precondition or goal becomes ``(not-p ?a ?b)``; every
effect that adds ``p`` deletes ``not-p`` and every effect that deletes ``p`` adds ``not-p``; the initial state
holds ``not-p`` for every type-compatible tuple of objects (and every tuple of the goal) for which ``p`` is false.

Limitation: STRIPS has no equality, so an action that adds ``(p ?x)`` and deletes ``(p ?y)`` and is grounded with
``?x = ?y`` leaves both ``p`` and ``not-p`` true for that object (pyperplan applies deletes before adds).
"""

from __future__ import annotations

import itertools
from dataclasses import replace

from skiros2_task.core.pddl import Action, Domain, Literal, Predicate, Problem

__all__ = ["COMPLEMENT_PREFIX", "compile_negations", "negated_predicates"]

COMPLEMENT_PREFIX = "not-"


def negated_predicates(domain: Domain, problem: Problem | None = None) -> list[str]:
    """The predicates used negatively in a precondition of ``domain`` or in the goal of ``problem``."""
    found = []
    literals = [lit for a in domain.actions.values() for lit in a.preconditions]
    if problem is not None:
        literals += problem.goal
    for lit in literals:
        if not lit.positive and lit.predicate not in found:
            found.append(lit.predicate)
    return found


def _complement_name(name, taken):
    candidate = COMPLEMENT_PREFIX + name
    while candidate in taken:
        candidate += "'"
    return candidate


def compile_negations(domain: Domain, problem: Problem, budget=None) -> tuple[Domain, Problem, dict[str, str]]:
    """A STRIPS domain and problem equivalent to ``domain``/``problem`` with negative preconditions and goals.

    The inputs are not modified. ``budget`` (a :class:`skiros2_task.core.budget.Budget`) counts the complement
    facts (the object tuples of a binary predicate grow with the square of the objects).

    Returns:
        (domain, problem, complements): ``complements`` maps each compiled predicate to its complement's name.
    """
    negated = negated_predicates(domain, problem)
    if not negated:
        return domain, problem, {}
    complements = {}
    predicates = dict(domain.predicates)
    for name in negated:
        c = _complement_name(name, predicates)
        complements[name] = c
        predicates[c] = Predicate(c, domain.predicates[name].arg_types)

    def positive(lit):
        if not lit.positive and lit.predicate in complements:
            return Literal(complements[lit.predicate], lit.args, True)
        return lit

    actions = {}
    for name, action in domain.actions.items():
        added = {(lit.predicate, lit.args) for lit in action.effects if lit.positive}
        effects = list(action.effects)
        for lit in action.effects:
            c = complements.get(lit.predicate)
            if c is None:
                continue
            if lit.positive:
                effects.append(Literal(c, lit.args, False))
            elif (lit.predicate, lit.args) not in added:  # adds win over deletes: p stays true, not-p false
                effects.append(Literal(c, lit.args, True))
        actions[name] = Action(action.name, action.parameters, [positive(lit) for lit in action.preconditions],
                               effects)
    new_domain = replace(domain, predicates=predicates, actions=actions, types=dict(domain.types))

    true_facts = {(lit.predicate, lit.args) for lit in problem.init if lit.positive}
    init = list(problem.init)
    for name, c in complements.items():
        pred = domain.predicates[name]
        candidates = [[o for o, t in problem.objects.items() if domain.is_a(t, types)] for types in pred.arg_types]
        tuples = {}
        for args in itertools.chain(itertools.product(*candidates),
                                    (lit.args for lit in problem.goal if lit.predicate == name)):
            if args in tuples or (name, args) in true_facts:
                continue
            tuples[args] = None
            if budget is not None:
                budget.count(1, "complement facts")
        init.extend(Literal(c, args) for args in tuples)
    new_problem = replace(problem, objects=dict(problem.objects), init=init,
                          goal=[positive(lit) for lit in problem.goal])
    return new_domain, new_problem, complements
