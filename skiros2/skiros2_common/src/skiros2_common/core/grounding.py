"""Parameter grounding ("autoparametrization"): fill a skill's abstract Element parameters from the world model.

Runs in the start phase of every skill node, after the blackboard values were read (reference §3.10). What
nobody named is not touched: grounding *fills Inferred parameters*; a Required parameter left out is an error
that names it, unless the skill's pre conditions single out exactly one element for it; Optional parameters are
never grounded.

1. Required parameters without any value fail the start: ``Missing required parameter(s): X, Y``.
2. *Stale values* (the fix of the original's issues #116 and #57): an Inferred Element parameter whose concrete
   value came from the blackboard (its own default is abstract) and that makes a pre condition fail (all of
   whose parameters are concrete) is reset to its template and grounded again. ``Robot`` is never re-grounded:
   the robot of a task is not swapped for another one to make a condition hold.
3. ``to_resolve`` = the Inferred and Required Element parameters whose first value is abstract (id number < 0).
   A Required one *left out* (it holds the template its skill declares; one given a different abstract element,
   e.g. any ``skiros:Starter`` for a ``skiros:Product``, was named and is grounded like an Inferred one) that no
   pre condition mentions fails the start at once (``Required parameter X was not given ...``, with the elements
   that would fit).
4. On a copy of the parameters, every pre condition writes its desired state into the abstract templates
   (``setDesiredState``): property values, types and relation placeholders towards other parameter keys.
5. Candidates of each key: ``wmi.resolve_elements(template)`` (type and subclasses, label, property values).
6. The relation placeholders between parameters constrain the candidates jointly; the first combination in
   candidate order that satisfies all of them wins (a depth-first search over the keys in parameter order,
   ``wmi.check_relation`` answers each pair once). A relation towards an Optional abstract parameter, and
   ontology-level (abstract) relations, are not used to choose: the pre conditions check them afterwards.
7. A Required key is grounded only when every combination that satisfies the relations has the same element for
   it (the search is repeated without that element: it must find nothing); else the start fails with
   ``Required parameter X was not given and N elements fit it (a, b, ...): give one``.
8. The chosen elements are written into the parameters. The caller then evaluates the pre conditions.

The one grounding algorithm of the stack: the skill engine calls :func:`ground`; the world-model client's
``_resolve_elements2`` and ``ground_params`` (the original's API) are :func:`candidate_tables` and
:func:`ground_first`, on the same candidates and relation checks.
"""

import copy

import skiros2_common.tools.logger as log
from skiros2_common.core.params import ParamHandler, ParamTypes
from skiros2_common.core.world_element import SELF, Element

__all__ = ["GroundingError", "candidate_tables", "ground", "ground_first", "missing_required", "stale_inferred"]

_MAX_CHECKS = 20000
_TAG = "grounding"
_LISTED = 5  # elements named in an error message


class GroundingError(Exception):
    """Grounding failed; the message names the parameters."""


def _concrete(e):
    return isinstance(e, Element) and e.getIdNumber() >= 0


def missing_required(params: ParamHandler):
    """The keys of the Required parameters that hold no value."""
    return [k for k, p in params.items() if p.paramType == ParamTypes.Required and not p._values]


def _all_concrete(params, keys):
    for k in keys:
        p = params._params.get(k)
        if p is None:
            return False
        if p._data_type is Element and not (p._values and _concrete(p._values[0])):
            return False
    return True


def stale_inferred(params: ParamHandler, preconditions, wmi):
    """The Inferred Element parameters holding a blackboard value that makes a pre condition fail."""
    candidates = set()
    for k, p in params.items():
        if k == "Robot" or p.paramType != ParamTypes.Inferred or p._data_type is not Element or not p._values:
            continue
        if not _concrete(p._values[0]):
            continue
        if p._default and _concrete(p._default[0]):
            continue  # pinned by its default (specify or the task's parameters): never re-grounded
        candidates.add(k)
    if not candidates:
        return []
    stale = []
    for c in preconditions:
        keys = c.getKeys()
        involved = [k for k in keys if k in candidates]
        if not involved or not _all_concrete(params, keys):
            continue
        if c.evaluate(params, wmi):
            continue
        for k in involved:
            if k not in stale:
                stale.append(k)
    return stale


def _template_copy(element):
    e = copy.deepcopy(element)
    return e


def _resolve_template(template):
    """The template as sent to ``resolve_elements``: type, label and properties (relation placeholders name
    parameter keys, which the world model cannot resolve)."""
    t = Element(template.type, template.label)
    t._properties = template._properties
    return t


class _RelationChecker:
    """Answers ``subject pred object == state`` for concrete elements, each question once."""

    def __init__(self, wmi):
        self._wmi = wmi
        self._cache = {}
        self.checks = 0

    def __call__(self, subj, pred, obj, state):
        key = (subj.id, pred, obj.id, state)
        answer = self._cache.get(key)
        if answer is None:
            self.checks += 1
            if self.checks > _MAX_CHECKS:
                raise GroundingError(f"grounding gave up after {_MAX_CHECKS} relation checks")
            check = getattr(self._wmi, "check_relation", None)
            if check is not None:
                answer = bool(check(subj, pred, obj, state, False))
            else:
                answer = bool(self._wmi.get_relations(subj.id, pred, obj.id)) == state
            self._cache[key] = answer
        return answer


def ground(params: ParamHandler, preconditions, wmi, label="", declared=None):
    """Ground the abstract Element parameters of a skill node in place.

    Args:
        params: the node's parameters, blackboard values already read.
        preconditions: the node's pre conditions (their keys are the node's keys).
        wmi: the world model interface (``resolve_elements``, ``check_relation`` or ``get_relations``,
            ``get_sub_classes`` for type conditions).
        label: the skill, for log lines.
        declared: key -> the template the skill declares for it (its description's default). A Required parameter
            whose abstract value differs from it was *named* by whoever started the skill (e.g. a plan's step
            asks for any ``skiros:Starter`` where the skill takes a ``skiros:Product``) and is grounded like an
            Inferred one; one still holding the declared template was left out. Without ``declared`` (or for a
            key it lacks) every abstract Required parameter counts as left out.

    Returns:
        The list of keys that were grounded.

    Raises:
        GroundingError: a Required parameter has no value, a template matches nothing, or no combination of
            candidates satisfies the relations between parameters.
    """
    missing = missing_required(params)
    if missing:
        raise GroundingError("Missing required parameter(s): " + ", ".join(missing))
    for k in stale_inferred(params, preconditions, wmi):
        log.info(_TAG, f"{label}: {k}={params[k].value.id} does not satisfy the pre conditions any more: "
                       "grounding it again")
        params[k].setDefault()
    to_resolve = []
    for k, p in params.items():
        if p._data_type is not Element or p.paramType == ParamTypes.Optional:
            continue
        if not p._values:
            raise GroundingError(f"Can't autoparametrize param {k}: it has no value and no template")
        if not _concrete(p._values[0]):
            to_resolve.append(k)
    if not to_resolve:
        return []
    required = [k for k in to_resolve if params[k].paramType == ParamTypes.Required
                and _left_out(params[k].value, (declared or {}).get(k))]
    if required:
        mentioned = set()
        for c in preconditions:
            mentioned.update(c.getKeys())
        for k in required:
            if k not in mentioned:
                raise GroundingError(_not_given(k, params[k].value, wmi.resolve_elements(
                    _resolve_template(params[k].value)), "no pre condition of the skill singles one out"))

    # the pre conditions write their desired state into copies of the abstract templates
    work = ParamHandler()
    for k, p in params.items():
        q = copy.copy(p)
        if p._data_type is Element and p._values and not _concrete(p._values[0]):
            q._values = [_template_copy(e) for e in p._values]
        work[k] = q
    for c in preconditions:
        c.setDesiredState(work)

    candidates = {}
    for k in to_resolve:
        template = work[k].value
        found = [e for e in wmi.resolve_elements(_resolve_template(template)) if _concrete(e)]
        if not found:
            if k in required:
                raise GroundingError(f"Required parameter {k} was not given, and no {template.type} in the world "
                                     f"model matches {_describe_template(template)}: give one")
            raise GroundingError(f"Can't autoparametrize param {k}: no {template.type} in the world model matches "
                                 f"{_describe_template(template)}")
        candidates[k] = found

    # relation placeholders between parameters: (subject key, predicate, object key, desired state)
    constraints = []
    for k in to_resolve:
        for r in work[k].value.getRelations():
            if r.get("abstract"):
                continue
            if r["src"] == SELF and isinstance(r["dst"], str) and r["dst"] in params:
                constraints.append((k, r["type"], r["dst"], r.get("state", True)))
            elif r["dst"] == SELF and isinstance(r["src"], str) and r["src"] in params:
                constraints.append((r["src"], r["type"], k, r.get("state", True)))
    fixed = {}
    usable = []
    for s, pred, o, state in constraints:
        ok = True
        for k in (s, o):
            if k in candidates:
                continue
            value = params[k].value
            if _concrete(value):
                fixed[k] = value
            else:
                ok = False  # an Optional abstract parameter: checked by the pre conditions afterwards
        if ok:
            usable.append((s, pred, o, state))

    check = _RelationChecker(wmi)
    choice = _search(to_resolve, candidates, fixed, usable, check)
    if choice is None:
        relations = ", ".join(f"{s} {p} {o}{'' if st else ' (not)'}" for s, p, o, st in usable)
        raise GroundingError(f"Can't autoparametrize params {', '.join(to_resolve)}: no combination of candidates "
                             f"satisfies {relations}")
    for k in required:
        fitting = [choice[k]]
        while len(fitting) <= _LISTED:
            others = [e for e in candidates[k] if all(e.id != f.id for f in fitting)]
            other = _search(to_resolve, {**candidates, k: others}, fixed, usable, check) if others else None
            if other is None:
                break
            fitting.append(other[k])
        if len(fitting) > 1:
            raise GroundingError(_not_given(k, params[k].value, fitting, "its pre conditions do not single one out",
                                            exact=False))
    for k in to_resolve:
        params[k].setValues([choice[k]])
    log.debug(_TAG, f"MatchWm {label}:" + "".join(f"[{k}={choice[k].printState()}]" for k in to_resolve))
    return to_resolve


def _left_out(value, template):
    """True unless ``value`` is an abstract element that differs from the declared ``template``."""
    if template is None:
        return True
    return value is template or value.printState(verbose=True) == template.printState(verbose=True)


def _not_given(key, template, fitting, why, exact=True):
    """The error text of a Required parameter left out; ``exact``: ``fitting`` holds every fitting element (else
    the search stopped after ``_LISTED + 1``)."""
    fitting = [e for e in fitting if _concrete(e)]
    if not fitting:
        return f"Required parameter {key} was not given, and no {template.type} in the world model fits it: give one"
    more = "" if len(fitting) <= _LISTED else ", ..."
    names = ", ".join(e.id for e in fitting[:_LISTED]) + more
    count = f"{len(fitting)}{'' if exact or len(fitting) <= _LISTED else ' or more'}"
    return (f"Required parameter {key} was not given and {count} elements fit it ({names}); {why}: give the "
            f"{template.type} it is about")


def _describe_template(template):
    props = ", ".join(f"{p.key}={p.values}" for p in template.properties)
    return f"'{template.label}' {props}".strip() if (template.label or props) else "(any)"


def _search(keys, candidates, fixed, constraints, check):
    """Depth-first search: the first assignment, in candidate order, that satisfies every constraint."""
    by_key: dict[str, list] = {k: [] for k in keys}
    order = {k: i for i, k in enumerate(keys)}
    for c in constraints:
        s, _, o, _ = c
        last = max(order.get(s, -1), order.get(o, -1))  # check a constraint once both ends are known
        by_key[keys[last]].append(c)
    assignment = dict(fixed)

    def value_of(k):
        return assignment[k]

    def visit(i):
        if i == len(keys):
            return True
        k = keys[i]
        for candidate in candidates[k]:
            assignment[k] = candidate
            if all(check(value_of(s), p, value_of(o), st) for s, p, o, st in by_key[k]):
                if visit(i + 1):
                    return True
        assignment.pop(k, None)
        return False

    if not visit(0):
        return None
    return {k: assignment[k] for k in keys}


# --- the original's candidate tables (WorldModelInterface._resolve_elements2) ---------------------------------

_MAX_ROWS = 10_000


def candidate_tables(params: ParamHandler, keys, wmi) -> dict:
    """Every candidate of the abstract Element params ``keys``, as the original's ``_resolve_elements2`` answers:
    ``{key: [Element, ...]}`` for a key tied to no other parameter, ``{(key, other, ...): [(Element, ...), ...]}``
    for keys tied by relation placeholders (their templates' relations whose other end is another parameter's
    key, written there by the pre conditions' ``setDesiredState``), each row satisfying every placeholder
    (``wmi.check_relation``), in candidate order. A tied parameter outside ``keys`` takes part with its value (a
    concrete element, or its template). Empty lists when nothing fits. Same candidates and relation checks as
    :func:`ground`.
    """
    keys = list(keys)
    found = {}
    for k in keys:
        template = params.getParamValue(k)
        found[k] = list(wmi.resolve_elements(_resolve_template(template))) if isinstance(template, Element) else []
    placeholders = []
    for k in keys:
        template = params.getParamValue(k)
        if not isinstance(template, Element):
            continue
        for r in template.getRelations():
            src, dst = r["src"], r["dst"]
            if src == SELF and isinstance(dst, str) and dst != k and _is_element_param(params, dst):
                p = (k, r["type"], dst, r.get("state", True), r.get("abstract", False))
            elif dst == SELF and isinstance(src, str) and src != k and _is_element_param(params, src):
                p = (src, r["type"], k, r.get("state", True), r.get("abstract", False))
            else:
                continue
            if p not in placeholders:
                placeholders.append(p)
    sides = {k: found[k] for k in keys}
    for s, _, o, _, _ in placeholders:
        for k in (s, o):
            if k not in sides:
                value = params.getParamValue(k)
                sides[k] = [value] if isinstance(value, Element) else []
    groups: list[list[str]] = []  # connected keys, in the order the placeholders name them
    for s, _, o, _, _ in placeholders:
        joined = [g for g in groups if s in g or o in g]
        merged = []
        for g in joined:
            groups.remove(g)
            merged += [k for k in g if k not in merged]
        merged += [k for k in (s, o) if k not in merged]
        groups.append(merged)
    result = {}
    known = {e.id: e for candidates in found.values() for e in candidates}
    for group in groups:
        rules = [p for p in placeholders if p[0] in group]
        result[tuple(group)] = _rows(group, sides, rules, wmi, known)
    coupled = {k for g in groups for k in g}
    for k in keys:
        if k not in coupled:
            result[k] = found[k]
    return result


def _is_element_param(params, key):
    return key in params and params[key].dataTypeIs(Element)


def _rows(columns, sides, rules, wmi, known):
    """Every assignment of ``columns`` (in candidate order) satisfying ``rules``, at most ``_MAX_ROWS``."""
    position = {k: i for i, k in enumerate(columns)}
    by_column: dict[str, list] = {k: [] for k in columns}
    for rule in rules:
        by_column[columns[max(position[rule[0]], position[rule[2]])]].append(rule)
    rows: list[tuple] = []
    row: dict = {}

    def holds(s, pred, o, state, abstract):
        kwargs = {"_known": known} if not abstract and _accepts_known(wmi) else {}
        return bool(wmi.check_relation(row[s], pred, row[o], state, abstract, **kwargs))

    def visit(i):
        if len(rows) >= _MAX_ROWS:
            return
        if i == len(columns):
            rows.append(tuple(row[k] for k in columns))
            return
        k = columns[i]
        for candidate in sides[k]:
            row[k] = candidate
            if all(holds(*rule) for rule in by_column[k]):
                visit(i + 1)
        row.pop(k, None)

    visit(0)
    return rows


def _accepts_known(wmi):
    try:
        import inspect

        return "_known" in inspect.signature(wmi.check_relation).parameters
    except (TypeError, ValueError):
        return False


def ground_first(keys, params: ParamHandler, target=None, wmi=None, label="") -> bool:
    """The original's ``ground_params``: the first candidate of each entry of :func:`candidate_tables` is
    specified into ``target`` (default ``params``). False (nothing specified, "Can t autoparametrize param X."
    logged) when an entry has no candidate."""
    matches = candidate_tables(params, keys, wmi)
    for k, found in matches.items():
        if not found:
            log.warn(label or "MatchWm", "Can t autoparametrize param {}.".format(
                ", ".join(k) if isinstance(k, tuple) else k))
            return False
    target = params if target is None else target
    chosen = []
    for k, found in matches.items():
        for key, e in (zip(k, found[0], strict=True) if isinstance(k, tuple) else [(k, found[0])]):
            target.specify(key, e)
            chosen.append((key, e))
    log.info("MatchWm", "{}:{}".format(label, "".join(f"[{k}={e.printState()}]" for k, e in chosen)))
    return True
