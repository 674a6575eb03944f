"""Checks of the parameter values a client sends to start a skill.

NaN and infinity are refused in every numeric value, also inside list and dict values and in the properties of
Element values: no skill is written for them (a ``wait`` of NaN seconds never ends, a pose with NaN cannot be
reached), and they cannot be written to the world model or compared.
"""

from __future__ import annotations

import math

from skiros2_common.core.world_element import Element

__all__ = ["non_finite"]

_MAX_DEPTH = 50


def non_finite(value, where="", depth=0):
    """Where the first NaN or infinite number in ``value`` is, e.g. ``nan``, ``[2]: inf``,
    ``['Speed']: -inf``, ``skiros:PositionX: nan``; None when every number is finite.

    ``value``: a number, a list, tuple or dict of values (nested), an Element (its property values), or anything
    else (not checked).
    """
    if isinstance(value, float):
        if not math.isfinite(value):
            return f"{where}: {value!r}" if where else repr(value)
        return None
    if depth > _MAX_DEPTH:
        return None
    if isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            found = non_finite(v, f"{where}[{i}]", depth + 1)
            if found:
                return found
    elif isinstance(value, dict):
        for k, v in value.items():
            found = non_finite(k, f"{where}[{k!r}] (key)", depth + 1) or non_finite(v, f"{where}[{k!r}]", depth + 1)
            if found:
                return found
    elif isinstance(value, Element):
        for prop in value.properties:
            found = non_finite(list(prop.values), f"{where}{' ' if where else ''}{prop.key}", depth + 1)
            if found:
                return found
    return None
