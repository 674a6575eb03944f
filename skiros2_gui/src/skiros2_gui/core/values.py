"""Values of properties and parameters as the text a user reads and types, and back, without loss.

The original GUI split any text with a comma into a list, printed floats with 4 decimals and showed an
empty label as ``None``. Here:

- a ``str`` is its text, commas and all; an empty text is the empty string;
- a ``float`` is written with ``repr`` (the shortest text that reads back as the same float) and read
  with ``float``; ``int`` likewise; a ``bool`` is ``true``/``false`` (the widgets use a check box);
- ``dict`` and ``list`` values are JSON;
- a property with several values is one JSON list of them, and its text is read back as a JSON list.

:func:`format_values` and :func:`parse_values` are inverse for every value the world model stores.
"""

from __future__ import annotations

import json
import math

__all__ = ["format_value", "format_values", "parse_value", "parse_values", "type_name"]

_TRUE = ("true", "1", "yes", "on")
_FALSE = ("false", "0", "no", "off")


def type_name(data_type):
    """``float``, ``str``, ... (``Element`` for world-model elements)."""
    return getattr(data_type, "__name__", str(data_type))


def _json_default(value):
    raise TypeError(f"{type(value).__name__} is not JSON")


def format_value(value):
    """The text of one value (see the module docstring)."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (dict, list, tuple)):
        return json.dumps(value, default=_json_default, ensure_ascii=False)
    if hasattr(value, "id") and hasattr(value, "type") and hasattr(value, "label"):  # an Element
        return value.id or value.label or value.type
    return str(value)


def parse_value(text, data_type):
    """The value of type ``data_type`` that ``text`` stands for.

    Raises:
        ValueError: the text is not a value of that type (the message says what was expected).
    """
    name = type_name(data_type)
    if data_type is str:
        return text
    stripped = text.strip()
    if data_type is bool:
        lowered = stripped.lower()
        if lowered in _TRUE:
            return True
        if lowered in _FALSE:
            return False
        raise ValueError(f"'{text}' is not a boolean: write true or false")
    if data_type is int:
        try:
            return int(stripped)
        except ValueError:
            raise ValueError(f"'{text}' is not an integer") from None
    if data_type is float:
        try:
            value = float(stripped)
        except ValueError:
            raise ValueError(f"'{text}' is not a number") from None
        if math.isnan(value) and stripped.lower() not in ("nan", "+nan", "-nan"):
            raise ValueError(f"'{text}' is not a number")
        return value
    if data_type in (dict, list, tuple):
        try:
            value = json.loads(stripped)
        except ValueError as exc:
            raise ValueError(f"'{text}' is not a JSON {name}: {exc}") from None
        if data_type is tuple and isinstance(value, list):
            return tuple(value)
        if not isinstance(value, data_type):
            raise ValueError(f"'{text}' is a JSON {type(value).__name__}, not a {name}")
        return value
    raise ValueError(f"values of type {name} cannot be typed in")


def format_values(values, multi=None):
    """The text of a property's values: one value as :func:`format_value`, several as a JSON list.

    Args:
        values: the list of values.
        multi: force the list form (True) or the single form (False); default: list form for 2+ values.
    """
    multi = len(values) > 1 if multi is None else multi
    if not multi:
        return format_value(values[0]) if values else ""
    return json.dumps([v if not isinstance(v, tuple) else list(v) for v in values], default=_json_default,
                      ensure_ascii=False)


def parse_values(text, data_type, multi=False):
    """The list of values ``text`` stands for (the inverse of :func:`format_values`).

    With ``multi`` the text is a JSON list whose items are of ``data_type`` (an empty text is no value);
    otherwise it is one value. An empty text for a non-string type is no value.

    Raises:
        ValueError: the text does not read as that.
    """
    if multi:
        if not text.strip():
            return []
        try:
            items = json.loads(text)
        except ValueError as exc:
            raise ValueError(f"'{text}' is not a JSON list of values: {exc}") from None
        if not isinstance(items, list):
            raise ValueError(f"'{text}' is not a JSON list of values")
        out = []
        for item in items:
            if data_type is float and isinstance(item, int) and not isinstance(item, bool):
                item = float(item)
            if data_type is tuple and isinstance(item, list):
                item = tuple(item)
            if not isinstance(item, data_type) or (data_type is int and isinstance(item, bool)):
                raise ValueError(f"{json.dumps(item)} in '{text}' is not a {type_name(data_type)}")
            out.append(item)
        return out
    if data_type is not str and not text.strip():
        return []
    return [parse_value(text, data_type)]
