"""Domain generation: a PDDL domain from the skills registered in a world model (reference §6.1).

Every skill individual (``skiros:Skill`` or a subclass) becomes an action named after its label, with its
Element parameters (``skiros:hasParam``, ``Robot`` included) as typed PDDL parameters. Its conditions become
literals:

- ``ConditionRelation`` / ``AbstractConditionRelation``: ``(<predicate> ?Subject ?Object)``;
- ``ConditionProperty`` with a string value and ``=``: the unary ``(<value> ?Subject)``
  (``ContainerState = "Empty"`` gives ``(Empty ?Gripper)``);
- ``ConditionHasProperty``: the unary ``(<property> ?Subject)``;
- a false desired state gives the negated literal.

Pre conditions are preconditions (plus ``(has-skill-<label> ?Robot)``, true for the robots that have the skill,
so that a multi-robot plan gives each step to a robot that can run it); hold conditions are preconditions too (a classical plan has no "over all"),
except those that contradict a precondition (e.g. the ``Busy`` hold condition of ``ParamOptions.Lock``: they
describe the state while the skill runs); post conditions are the effects. A skill is an action only with at
least one precondition and one effect. Conditions the planner cannot use (numeric comparisons, which pyperplan
does not support; IsSpecified, Generate, OnType, Or conditions) are skipped and listed in
:attr:`PlanningDomain.skipped` with the reason.

The world model is read through an object with the methods of ``WorldModelInterface`` that are used here:
``resolve_elements(template)``, ``get_element(id)`` and ``get_sub_classes(cls)`` (the ROS node passes the real
interface; tests pass an in-process one).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from skiros2_common.core.world_element import SELF, Element
from skiros2_task.core.pddl import ROOT_TYPE, Action, Domain, Literal, Parameter, Predicate
from skiros2_world_model.core.errors import WorldModelError

__all__ = ["DomainError", "PlanningDomain", "PredicateSource", "Skipped", "build_type_hierarchy",
           "generate_domain"]

SKILL_CLASS = "skiros:Skill"
_RELATION = "skiros:ConditionRelation"
_ABSTRACT_RELATION = "skiros:AbstractConditionRelation"
_PROPERTY = "skiros:ConditionProperty"
_HAS_PROPERTY = "skiros:ConditionHasProperty"
_ROLES = (("skiros:hasPreCondition", "pre"), ("skiros:hasHoldCondition", "hold"), ("skiros:hasPostCondition", "post"))


class DomainError(Exception):
    """The world model cannot be read into a domain (e.g. a skill element refers to a missing element)."""


@dataclass(frozen=True)
class PredicateSource:
    """Where the facts of a predicate come from in the world model.

    ``kind``: ``relation`` (scene relation ``iri``), ``abstract_relation`` (a class restriction on ``iri``
    between the types), ``property_value`` (property ``iri`` has ``value``), ``has_property`` (property ``iri``
    has a value), ``has_skill`` (the robot has a skill labelled ``value``).
    """

    kind: str
    iri: str
    value: object = None

    @property
    def arity(self):
        return 2 if self.kind in ("relation", "abstract_relation") else 1


@dataclass(frozen=True)
class Skipped:
    """A skill or condition left out of the domain, and why."""

    skill: str
    condition: str
    reason: str

    def __str__(self):
        what = f"skill {self.skill}" + (f", condition {self.condition}" if self.condition else "")
        return f"{what}: {self.reason}"


@dataclass
class _ActionSpec:
    label: str
    skill_type: str
    param_classes: dict[str, str]
    preconditions: list[Literal]
    effects: list[Literal]


@dataclass
class PlanningDomain:
    """The skills as planning actions, before the problem's object types are known.

    Attributes:
        domain: the PDDL domain (types: the parameter classes and their hierarchy).
        sources: predicate name -> :class:`PredicateSource`.
        skipped: the skills and conditions left out, with the reasons (log them).
        skill_types: action (skill label) -> skill type.
        skill_robots: skill label -> ids of the robots that have it (``robot skiros:hasSkill skill``).
    """

    domain: Domain
    sources: dict[str, PredicateSource] = field(default_factory=dict)
    skipped: list[Skipped] = field(default_factory=list)
    skill_types: dict[str, str] = field(default_factory=dict)
    skill_robots: dict[str, set] = field(default_factory=dict)
    _specs: list[_ActionSpec] = field(default_factory=list, repr=False)

    @property
    def param_classes(self) -> list[str]:
        """The classes of all action parameters (sorted)."""
        return sorted({c for s in self._specs for c in s.param_classes.values()})

    def action_keys(self, label: str) -> list[str]:
        """The parameter keys of an action, in PDDL order."""
        return self.domain.actions[label].keys

    def build(self, sub_classes, extra_types=()) -> Domain:
        """The PDDL domain over the parameter classes and ``extra_types`` (the problem's object types):
        the type tree follows the ontology; a parameter whose class has subclasses outside its branch of the
        tree (multiple inheritance) is typed ``(either ...)``.

        Args:
            sub_classes: ``cls -> [cls and all its subclasses]`` (``wmi.get_sub_classes``).
        """
        parents, expand = build_type_hierarchy(list(self.param_classes) + list(extra_types), sub_classes)
        domain = Domain(self.domain.name, types=parents)
        arg_types: dict[str, list[set]] = {}
        for spec in self._specs:
            params = tuple(Parameter(k, expand[c]) for k, c in spec.param_classes.items())
            domain.add_action(Action(spec.label, params, list(spec.preconditions), list(spec.effects)))
            for lit in spec.preconditions + spec.effects:
                slots = arg_types.setdefault(lit.predicate, [set() for _ in lit.args])
                for slot, key in zip(slots, lit.args, strict=True):
                    slot.update(expand[spec.param_classes[key]])
        for name in self.sources:
            slots = arg_types.get(name)
            if slots is not None:  # else only used by skills that are not actions
                domain.add_predicate(Predicate(name, tuple(tuple(sorted(s)) for s in slots)))
        return domain


def build_type_hierarchy(types, sub_classes):
    """A PDDL type tree for ontology classes.

    Args:
        types: class names.
        sub_classes: ``cls -> [cls and all its subclasses]``.

    Returns:
        (parents, expand): ``parents`` type -> parent type (``ROOT_TYPE`` at the top); ``expand`` type -> the
        type list a parameter of that class needs (the type itself, plus subclasses that the tree puts on
        another branch because they have several parents among ``types``).
    """
    types = sorted(set(types) - {ROOT_TYPE})
    subs = {t: set(sub_classes(t)) for t in types}
    below = {t: {u for u in types if u != t and u in subs[t]} for t in types}
    parents = {}
    for t in types:
        supers = [p for p in types if t in below[p] and p not in below[t]]
        minimal = [p for p in supers if not any(q in below[p] and p not in below[q] for q in supers if q != p)]
        parents[t] = minimal[0] if minimal else ROOT_TYPE

    def chain(t):
        out = [t]
        while parents.get(out[-1], ROOT_TYPE) != ROOT_TYPE:
            out.append(parents[out[-1]])
        return out

    expand = {}
    for t in types:
        missing = [u for u in sorted(below[t]) if t not in chain(u)]
        kept = [u for u in missing if not any(a in missing for a in chain(u)[1:])]
        expand[t] = (t, *kept)
    return parents, expand


def _value(e, key, default=None):
    return e.getProperty(key).value if e.hasProperty(key, not_none=True) else default


def _unique_name(base, source, sources):
    name, n = base, 1
    while name in sources and sources[name] != source:
        n += 1
        name = f"{base}-{source.kind}" if n == 2 else f"{base}-{source.kind}-{n}"
    return name


class _Builder:
    def __init__(self, wmi, name):
        self.wmi = wmi
        self.result = PlanningDomain(Domain(name))
        self.names: dict[PredicateSource, str] = {}
        self.seen: set[str] = set()

    def skip(self, skill, condition, reason):
        self.result.skipped.append(Skipped(skill, condition, reason))

    def predicate(self, source: PredicateSource, base: str) -> str:
        name = self.names.get(source)
        if name is None:
            name = _unique_name(base, source, self.result.sources)
            self.names[source] = name
            self.result.sources[name] = source
        return name

    def get(self, eid, what):
        try:
            return self.wmi.get_element(eid)
        except WorldModelError as e:  # WmException (or the store's error, in process)
            raise DomainError(f"{what}: cannot read {eid} from the world model: {e}") from None

    def literal(self, label, c, params):
        """The literal of a condition element, or None (recorded as skipped)."""
        kind = c.type
        subj = _value(c, "skiros:hasSubject")
        state = bool(_value(c, "skiros:desiredState", True))
        pred = _value(c, "skiros:appliedOnType")
        if kind in (_RELATION, _ABSTRACT_RELATION):
            obj = _value(c, "skiros:hasObject")
            args = (subj, obj)
            source = PredicateSource("abstract_relation" if kind == _ABSTRACT_RELATION else "relation", pred)
            base = pred
        elif kind == _PROPERTY:
            op, value = _value(c, "skiros:operator", "="), _value(c, "skiros:desiredValue")
            if not isinstance(value, str):
                self.skip(label, c.label, f"{pred} {op} {value!r}: a numeric (function) condition; pyperplan "
                                          "plans without numeric fluents, so it is ignored")
                return None
            if op not in ("=", "=="):
                self.skip(label, c.label, f"{pred} {op} {value!r}: only '=' on a string value becomes a predicate")
                return None
            args, source, base = (subj,), PredicateSource("property_value", pred, value), value
        elif kind == _HAS_PROPERTY:
            args, source, base = (subj,), PredicateSource("has_property", pred), pred
        else:
            self.skip(label, c.label, f"a {kind} does not describe the world state: not used for planning")
            return None
        if not pred or any(not a for a in args):
            self.skip(label, c.label, f"incomplete {kind} (predicate {pred!r}, arguments {args})")
            return None
        missing = [a for a in args if a not in params]
        if missing:
            self.skip(label, c.label, f"refers to {', '.join(missing)}, not an Element parameter of the skill")
            return None
        return Literal(self.predicate(source, base), tuple(args), state)

    def add_skill(self, skill: Element):
        label = skill.label
        if skill.hasProperty("skiros:AvailableForPlanning", not_none=True) and \
                skill.getProperty("skiros:AvailableForPlanning").value is False:
            self.skip(label, "", "not available for planning (skiros:AvailableForPlanning false)")
            return
        robots = {r["src"] for r in skill.getRelations(obj=SELF, pred="skiros:hasSkill")}
        self.result.skill_robots.setdefault(label, set()).update(robots)
        if label in self.seen:
            return  # the same skill on another robot: one action (reference §6.1)
        self.seen.add(label)
        params = {}
        for r in skill.getRelations(subj=SELF, pred="skiros:hasParam"):
            p = self.get(r["dst"], f"skill {label}")
            params[p.label] = _value(p, "skiros:DataType", "sumo:Object")
        literals = {"pre": [], "hold": [], "post": []}
        for pred, role in _ROLES:
            for r in sorted(skill.getRelations(subj=SELF, pred=pred), key=lambda r: r["dst"]):
                c = self.get(r["dst"], f"skill {label}")
                lit = self.literal(label, c, params)
                if lit is not None and lit not in literals[role]:
                    literals[role].append(lit)
        pre = literals["pre"]
        for lit in literals["hold"]:
            if lit.negated() in pre:
                self.skip(label, "", f"hold condition {lit} contradicts a precondition: it describes the state "
                                     "while the skill runs, not before")
            elif lit not in pre:
                pre.append(lit)
        if not pre or not literals["post"]:
            self.skip(label, "", "not an action: it needs at least one usable precondition and one effect "
                                 f"({len(pre)} preconditions, {len(literals['post'])} effects)")
            return
        if robots and "Robot" in params:  # only the robots that have the skill can run it
            source = PredicateSource("has_skill", "skiros:hasSkill", label)
            pre.append(Literal(self.predicate(source, f"has-skill-{label}"), ("Robot",)))
        self.result.skill_types[label] = skill.type
        self.result._specs.append(_ActionSpec(label, skill.type, params, pre, literals["post"]))


def generate_domain(wmi, name="skiros", skills=None) -> PlanningDomain:
    """The planning domain of the skills registered in the world model.

    Args:
        wmi: the world model interface (``resolve_elements``, ``get_element``, ``get_sub_classes``).
        name: the domain name.
        skills: the skill elements to use (default: every individual of ``skiros:Skill``).

    Returns:
        PlanningDomain: its ``domain`` is typed over the parameter classes; ``skipped`` lists what was left out.

    Raises:
        DomainError: a skill refers to a parameter or condition element that cannot be read.
    """
    builder = _Builder(wmi, name)
    if skills is None:
        skills = wmi.resolve_elements(Element(SKILL_CLASS))
    for skill in sorted(skills, key=lambda s: s.id):
        builder.add_skill(skill)
    result = builder.result
    result.domain = result.build(wmi.get_sub_classes)
    return result
