"""Problem generation: objects, initial state and goal from the world model (reference §6.2).

- Objects: the world-model instances of every action parameter class (subclasses included), each under its
  own class (the type tree of :meth:`PlanningDomain.build` places it under the parameter classes), plus the
  elements the goal names.
- Initial state: ``relation`` predicates from the scene relations (sub-properties included: the interface's
  ``get_relations`` answers them); ``abstract_relation`` predicates from the ontology's class restrictions
  between the objects' types; unary predicates from the objects' properties; ``has-skill-<label>`` for the
  robots that have the skill. The complement facts of the
  compiled negative preconditions and goals are added by :mod:`skiros2_task.core.negation`.
- Goal: :func:`skiros2_task.core.goals.parse_goals`, ``forall`` expanded over the instances of its types.
  A template individual of the ontology (``skiros:starter``) may stand for an element in the goal (the original's
  abstract objects): it becomes an object of its class; its facts are those of the elements whose
  ``skiros:hasTemplate`` is that template, and in the plan it is an abstract element, grounded to one of them
  when the step runs. A goal naming an unknown element, predicate or template raises a :class:`GoalError`
  saying which.
- Relations that a reasoner computes (``wmi.get_reasoner(predicate)`` answers; e.g. the spatial reasoner's) are
  evaluated for every type-compatible pair of objects (``wmi.get_relations(s, p, o)`` computes them) instead of
  being read from the stored relations.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from skiros2_common.core.conditions import AbstractConditionRelation
from skiros2_common.core.params import ParamHandler, ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_task.core.budget import Budget
from skiros2_task.core.domain import PlanningDomain
from skiros2_task.core.goals import Forall, GoalError, parse_goals
from skiros2_task.core.negation import compile_negations
from skiros2_task.core.pddl import Domain, Literal, Problem
from skiros2_world_model.core.errors import WorldModelError

__all__ = ["GoalError", "PlanningTask", "generate_problem"]


@dataclass
class PlanningTask:
    """A STRIPS domain and problem ready for the planner, and what maps a plan back to the world model.

    Attributes:
        domain: the compiled domain (complement predicates included).
        problem: the compiled problem.
        elements: object name (world-model id) -> Element.
        complements: predicate -> its complement predicate (see :mod:`skiros2_task.core.negation`).
        planning_domain: the domain generation result (sources, skipped conditions, skill types).
    """

    domain: Domain
    problem: Problem
    elements: dict[str, Element] = field(default_factory=dict)
    complements: dict[str, str] = field(default_factory=dict)
    planning_domain: PlanningDomain | None = None

    def action_keys(self, label: str) -> list[str]:
        """The parameter keys of an action (skill label), in the order of a plan step's arguments."""
        return self.domain.actions[label].keys


def _get_element(wmi, eid):
    try:
        return wmi.get_element(eid)
    except WorldModelError:  # no such element
        return None


class _ProblemBuilder:
    def __init__(self, wmi, pdomain: PlanningDomain, budget: Budget):
        self.wmi = wmi
        self.pdomain = pdomain
        self.budget = budget
        self.elements: dict[str, Element] = {}
        self.templates: dict[str, Element] = {}  # goal objects that are template individuals
        self._subs: dict[str, set] = {}

    def sub_classes(self, cls):
        found = self._subs.get(cls)
        if found is None:
            found = self._subs[cls] = set(self.wmi.get_sub_classes(cls))
        return found

    def add_instances(self, cls):
        for e in self.wmi.resolve_elements(Element(cls)):
            self.elements.setdefault(e.id, e)

    def instances(self, cls):
        self.add_instances(cls)
        subs = self.sub_classes(cls)
        return [eid for eid, e in self.elements.items() if e.type in subs and eid not in self.templates]

    def predicate(self, name, part):
        preds = self.pdomain.sources
        if name in preds:
            return name
        lower = {p.lower(): p for p in preds}
        if name.lower() in lower:
            return lower[name.lower()]
        known = ", ".join(sorted(preds)) or "none (no skill has usable conditions)"
        raise GoalError(f"goal {part}: unknown predicate '{name}'; the skills' predicates are: {known}")

    def object(self, token, part):
        if token in self.elements:
            return token
        e = _get_element(self.wmi, token)
        if e is not None:
            self.elements[e.id] = e
            return e.id
        template = self.template(token)
        if template is not None:
            return token
        if "-" not in token.split(":", 1)[-1]:
            raise GoalError(f"goal {part}: '{token}' is neither a world-model element nor a template individual "
                            "of the ontology; name an element id (skiros:LargeBox-80) or a template (skiros:starter)")
        raise GoalError(f"goal {part}: no element '{token}' in the world model")

    def template(self, token):
        """The template individual ``token`` as a goal object (an abstract element of its class, grounded when the
        step runs), or None when the ontology has no such individual."""
        if token in self.templates:
            return self.templates[token]
        get = getattr(self.wmi, "get_template_element", None)
        if get is None:
            return None
        try:
            template = get(token)
        except WorldModelError:  # no such individual
            return None
        if template is None or not template.type or template.type == "Unknown":
            return None
        self.templates[token] = template
        self.elements[token] = Element(template.type)  # abstract: the executing skill manager grounds it
        return template

    def templates_of(self):
        """Element id -> the template names it has (``skiros:hasTemplate``) among the goal's templates."""
        out = {}
        if not self.templates:
            return out
        for eid, e in self.elements.items():
            if eid in self.templates:
                continue
            names = {r["dst"] for r in e.getRelations(pred="skiros:hasTemplate") if r["dst"] in self.templates}
            if e.hasProperty("skiros:Template", not_none=True):
                value = e.getProperty("skiros:Template").value
                if value in self.templates:
                    names.add(value)
            if names:
                out[eid] = names
        return out

    def reasoner_of(self, predicate):
        """The reasoner that computes ``predicate`` (relations such as the spatial ones), or None."""
        get = getattr(self.wmi, "get_reasoner", None)
        if get is None:
            return None
        try:
            return get(predicate)
        except Exception:  # KeyError: no reasoner owns it (or none can be loaded)
            return None

    def domain_of(self, cls):
        """The instances a forall variable of class ``cls`` ranges over."""
        try:
            return self.instances(cls)
        except WorldModelError as e:  # an unknown class
            raise GoalError(f"goal forall over {cls}: {e}") from None

    def expansion_size(self, goal):
        """How many facts ``goal`` expands to (before duplicates are dropped)."""
        if not isinstance(goal, Forall):
            return 1
        size = 1
        for _var, cls in goal.variables:
            size *= len(self.domain_of(cls))
        return size * sum(self.expansion_size(g) for g in goal.body)

    def facts(self, goal, binding, out):
        """Adds the ground literals of ``goal`` under ``binding`` to ``out`` (a dict used as an ordered set)."""
        budget = self.budget
        if isinstance(goal, Forall):
            if not binding:  # the outermost forall: refuse at once what cannot fit
                budget.allow(self.expansion_size(goal), "goal " + _forall_text(goal))
            domains = [self.domain_of(cls) for _var, cls in goal.variables]
            names = [v for v, _ in goal.variables]
            for values in itertools.product(*domains):
                budget.tick()
                inner = dict(binding, **dict(zip(names, values, strict=True)))
                for g in goal.body:
                    self.facts(g, inner, out)
            return
        part = "(" + " ".join((goal.predicate,) + goal.args) + ")"
        name = self.predicate(goal.predicate, part)
        arity = self.pdomain.sources[name].arity
        if arity != len(goal.args):
            raise GoalError(f"goal {part}: {name} takes {arity} argument(s), not {len(goal.args)}")
        args = tuple(binding[a] if a.startswith("?") else self.object(a, part) for a in goal.args)
        lit = Literal(name, args, goal.positive)
        if lit not in out:
            out[lit] = None
            budget.count(1, "goal facts")

    def init(self, domain: Domain, objects):
        budget = self.budget
        init = {}

        def add(lit):
            if lit not in init:
                init[lit] = None
                budget.count(1, "initial facts")

        for name, source in self.pdomain.sources.items():
            pred = domain.predicates.get(name)
            if pred is None:
                continue
            candidates = [[o for o in objects if domain.is_a(objects[o], types)] for types in pred.arg_types]
            if source.kind == "relation":
                self._relations(name, source, candidates, add)
            elif source.kind == "abstract_relation":
                for lit in self._abstract(name, source, candidates):
                    add(lit)
            elif source.kind == "has_skill":
                robots = self.pdomain.skill_robots.get(source.value, set())
                for o in candidates[0]:
                    if o in robots:
                        add(Literal(name, (o,)))
            else:
                for o in candidates[0]:
                    budget.tick()
                    e = self.templates.get(o) or self.elements[o]
                    if source.kind == "property_value":
                        holds = e.hasProperty(source.iri, source.value)
                    else:
                        holds = e.hasProperty(source.iri, not_none=True)
                    if holds:
                        add(Literal(name, (o,)))
        return list(init)

    def _relations(self, name, source, candidates, add):
        """Facts of a relation predicate: the scene's relations, or the reasoner's where one computes it; a
        template object ``T`` has the relations of the elements whose ``skiros:hasTemplate`` is ``T``."""
        allowed = [set(c) for c in candidates]
        templates = self.templates_of()

        def found(s, d):
            for subj in {s} | templates.get(s, set()):
                for obj in {d} | templates.get(d, set()):
                    if subj in allowed[0] and obj in allowed[1]:
                        add(Literal(name, (subj, obj)))

        if self.reasoner_of(source.iri) is not None:
            concrete = [[o for o in c if o not in self.templates] for c in candidates]
            for s, d in itertools.product(*concrete):
                self.budget.tick()
                if s != d and self.wmi.get_relations(s, source.iri, d):
                    found(s, d)
            return
        for r in self.wmi.get_relations("", source.iri, ""):
            self.budget.tick()
            found(r["src"], r["dst"])

    def _abstract(self, name, source, candidates):
        cond = AbstractConditionRelation(name, source.iri, "Subject", "Object", True)
        cache, out = {}, []
        for s, d in itertools.product(*candidates):
            self.budget.tick()
            se, de = self.templates.get(s) or self.elements[s], self.templates.get(d) or self.elements[d]
            key = (se.type, de.type, s in self.templates, d in self.templates)
            if key not in cache:
                ph = ParamHandler()
                ph.addParam("Subject", se, ParamTypes.Required)
                ph.addParam("Object", de, ParamTypes.Required)
                cache[key] = cond.evaluate(ph, self.wmi)
            if cache[key]:
                out.append(Literal(name, (s, d)))
        return out


def _forall_text(goal):
    variables = " ".join(f"{v} - {cls}" for v, cls in goal.variables)
    return f"(forall ({variables}) ...)"


def generate_problem(wmi, pdomain: PlanningDomain, goals, name="p01", budget=None) -> PlanningTask:
    """The planning task for ``goals`` in the current world model.

    Args:
        wmi: the world model interface (``resolve_elements``, ``get_element``, ``get_relations``,
            ``get_sub_classes``; ``query_ontology`` for abstract relations).
        pdomain: :func:`skiros2_task.core.domain.generate_domain`'s result.
        goals: a goal string (or a list of them), see :mod:`skiros2_task.core.goals`.
        name: the problem name.
        budget: the time, size and cancel bounds (:class:`skiros2_task.core.budget.Budget`; default: none).

    Raises:
        GoalError: a malformed goal, an unknown predicate or element, a template individual as goal object.
        BudgetExceeded: the goal or the problem needs more time or facts than the budget allows.
        Cancelled: the budget's cancel flag was set.
    """
    budget = budget if budget is not None else Budget.unlimited()
    budget.enter("goal parsing")
    parsed = parse_goals(goals, budget)
    budget.facts = 0  # the parsed facts are counted again as they are grounded
    builder = _ProblemBuilder(wmi, pdomain, budget)
    budget.enter("reading the objects")
    for cls in pdomain.param_classes:
        budget.check()
        builder.add_instances(cls)
    budget.enter("goal expansion")
    goal = {}
    for g in parsed:
        builder.facts(g, {}, goal)
    objects = {eid: e.type for eid, e in builder.elements.items()}
    domain = pdomain.build(builder.sub_classes, set(objects.values()))
    budget.enter("the initial state")
    init = builder.init(domain, objects)
    problem = Problem(name, objects, init, list(goal))
    budget.enter("compiling negative conditions")
    domain, problem, complements = compile_negations(domain, problem, budget)
    return PlanningTask(domain, problem, builder.elements, complements, pdomain)
