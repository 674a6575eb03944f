"""A key with a typed list of values: the building block of parameters and element properties."""

from __future__ import annotations

import ast
import time
from typing import Any

import skiros2_common.tools.logger as log

_TRUE_STRINGS = ("true", "1", "yes", "on")
_FALSE_STRINGS = ("false", "0", "no", "off", "")
_PRINT_LIMIT = 500


def parse_bool(text: str) -> bool:
    """Reads a bool from its usual spellings ("true"/"false", "1"/"0", "yes"/"no", "on"/"off").

    Raises:
        ValueError: the text is none of them.
    """
    lowered = text.strip().lower()
    if lowered in _TRUE_STRINGS:
        return True
    if lowered in _FALSE_STRINGS:
        return False
    raise ValueError(f"'{text}' is not a boolean (use true or false)")


class EmptyListError(ValueError, IndexError):
    """A Property made from an empty list, which has no type (the original raised IndexError here)."""


class Property:
    """A key with a typed, ordered list of values.

    Args:
        key: the property name, e.g. ``"skiros:PositionX"``.
        value: a single value (the type is taken from it), a non-empty list of values of one type,
            or a type (``str``, ``float``, ``Element`` ...) for a property without values.

    Raises:
        ValueError: a list mixing types; an empty list (EmptyListError, also an IndexError).

    Setters log a type mismatch and ignore the value, as the original SkiROS2 does; skill
    libraries rely on that. Ints are accepted (and converted) where floats are expected.
    """

    _data_type: type
    _values: list[Any]

    def __init__(self, key: str, value: Any) -> None:
        self._key = key
        self.last_update = time.time()
        if isinstance(value, type):
            self._data_type = value
            self._values = []
        elif isinstance(value, list):
            if not value:
                raise EmptyListError(f"Property {key}: an empty list has no type; pass the type instead")
            self._data_type = type(value[0])
            for v in value:
                if not self._accepts(v):
                    raise ValueError(f"Property {key}: mixed types in {value!r}")
            self._values = [self._coerce(v) for v in value]
        else:
            self._data_type = type(value)
            self._values = [value]

    # --- type checks ---------------------------------------------------------------------------
    def _accepts(self, value: Any) -> bool:
        if isinstance(value, self._data_type):
            return True
        return self._data_type is float and isinstance(value, int) and not isinstance(value, bool)

    def _coerce(self, value: Any) -> Any:
        if self._data_type is float and not isinstance(value, float):
            return float(value)
        return value

    def _mismatch(self, where: str, value: Any) -> None:
        log.error(where, f"{self._key}: input {repr(value)[:200]} ({type(value).__name__}) is not of type {self._data_type.__name__}. Ignored.")

    def _touch(self) -> None:
        self.last_update = time.time()

    def dataType(self) -> type:
        """The type of the values."""
        return self._data_type

    def dataTypeIs(self, value: Any) -> bool:
        """For a type: True if it is this property's type (exactly, as the original). For an instance: True if
        the property accepts it (an instance of the type; an int where floats are expected)."""
        if isinstance(value, type):
            return value is self._data_type
        return self._accepts(value)

    def makeInstance(self) -> Any:
        """A new default instance of the property's type (e.g. ``0.0`` for float)."""
        return self._data_type()

    # --- access ---------------------------------------------------------------------------------
    @property
    def key(self) -> str:
        return self._key

    @key.setter
    def key(self, key: str) -> None:
        self._key = key

    @property
    def value(self) -> Any:
        """The first value, or None when there is none."""
        return self._values[0] if self._values else None

    @value.setter
    def value(self, value: Any) -> None:
        self.setValue(value)

    @property
    def values(self) -> list[Any]:
        """The list of values itself (in-place changes are seen by every holder)."""
        return self._values

    @values.setter
    def values(self, values: Any) -> None:
        self.setValues(values)

    def isSpecified(self) -> bool:
        """True if the property holds at least one value."""
        return len(self._values) > 0

    def isList(self) -> bool:
        """True if the property holds more than one value."""
        return len(self._values) > 1

    def getValue(self, index: int = 0) -> Any:
        """The value at ``index``; None when the property has no value.

        Raises:
            IndexError: the property has values, but not at ``index``.
        """
        if not self._values:
            return None
        return self._values[index]

    def getValues(self) -> list[Any]:
        return self._values

    def find(self, value: Any) -> int:
        """Index of the first value equal to ``value``, or -1."""
        for i, v in enumerate(self._values):
            if v is value or v == value:
                return i
        return -1

    # --- modification ---------------------------------------------------------------------------
    def setValue(self, value: Any, index: int = 0) -> None:
        """Sets the value at ``index`` (an index past the end appends). Logs and ignores a type mismatch."""
        if not self._accepts(value):
            self._mismatch("setValue", value)
            return
        value = self._coerce(value)
        if index < len(self._values):
            self._values[index] = value
        else:
            self._values.append(value)
        self._touch()

    def setValues(self, values: Any) -> bool:
        """Replaces all values with a fresh list; ``None`` clears. Logs and ignores a type mismatch.

        Returns:
            bool: False when the values were ignored.
        """
        if values is None:
            self._values = []
        elif isinstance(values, (list, tuple)):
            for v in values:
                if not self._accepts(v):
                    self._mismatch("setValues", v)
                    return False
            self._values = [self._coerce(v) for v in values]
        else:
            if not self._accepts(values):
                self._mismatch("setValues", values)
                return False
            self._values = [self._coerce(values)]
        self._touch()
        return True

    def addValue(self, value: Any) -> None:
        """Appends a value. Logs and ignores a type mismatch."""
        if not self._accepts(value):
            self._mismatch("addValue", value)
            return
        self._values.append(self._coerce(value))
        self._touch()

    def removeValue(self, value: Any) -> bool:
        """Removes the first value equal to ``value``; returns True if one was removed."""
        index = self.find(value)
        if index < 0:
            return False
        del self._values[index]
        self._touch()
        return True

    def unset(self) -> None:
        """Removes every value (the type stays)."""
        self._values = []
        self._touch()

    def _value_from_str(self, text: str) -> Any:
        if self._data_type is bool:
            return parse_bool(text)
        if self._data_type in (dict, list, tuple):
            return self._data_type(ast.literal_eval(text))
        return self._data_type(text)

    def setValueFromStr(self, text: str, index: int = 0) -> None:
        """Parses ``text`` with the property's type and sets it at ``index``.

        Raises:
            ValueError: the text does not parse as the property's type.
        """
        try:
            value = self._value_from_str(text)
        except (ValueError, SyntaxError, TypeError) as e:
            raise ValueError(f"{self._key}: cannot read '{text}' as {self._data_type.__name__}: {e}") from e
        self.setValue(value, index)

    def setValuesFromStr(self, text: str) -> None:
        """Parses a ``;``-separated list of values and sets them all (nothing changes when one does not parse).

        As the original, every item counts: ``""`` is one empty item (``[""]`` for a str property; an error for
        a number).

        Raises:
            ValueError: an item does not parse as the property's type.
        """
        parsed = []
        for item in text.split(";"):
            try:
                parsed.append(self._value_from_str(item))
            except (ValueError, SyntaxError, TypeError) as e:
                raise ValueError(f"{self._key}: cannot read '{item}' as {self._data_type.__name__}: {e}") from e
        self.setValues(parsed)

    def getValuesStr(self) -> str:
        """The values as a ``;``-separated string."""
        return ";".join(str(v) for v in self._values)

    def printState(self) -> str:
        """``"key:[v1, v2]"``; a value list of 500 characters or more is cut to its first 500 and ``" ...]"``."""
        values = str(self._values)
        return f"{self._key}:{values}" if len(values) < _PRINT_LIMIT else f"{self._key}:{values[:_PRINT_LIMIT]} ...]"

    def __repr__(self) -> str:
        return self.printState()
