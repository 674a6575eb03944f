"""Small helpers on ontology names ("prefix:Name" light strings) shared by the SkiROS2 packages."""

import re

DEFAULT_PREFIX = "skiros"


def split_lightstring(name, default_prefix=DEFAULT_PREFIX):
    """``"cora:Robot"`` -> ``("cora", "Robot")``; ``":Robot"`` and ``"Robot"`` get the default prefix."""
    prefix, sep, local = name.partition(":")
    if not sep:
        return default_prefix, name
    return (prefix or default_prefix), local


def with_prefix(name, default_prefix=DEFAULT_PREFIX):
    """Normalises a type name: ``"Wait"`` and ``":Wait"`` -> ``"skiros:Wait"``; ``"x:Y"`` unchanged."""
    prefix, local = split_lightstring(name, default_prefix)
    return f"{prefix}:{local}"


def camelize(name):
    """``"skiros2_std_skills"`` -> ``"Skiros2StdSkills"`` (names of the skill class hierarchy)."""
    return "".join(part[:1].upper() + part[1:] for part in re.split(r"[_\W]+", name) if part)


def as_list(value):
    """``None`` -> ``[]``, a list stays, anything else -> ``[value]``."""
    if value is None:
        return []
    return value if isinstance(value, list) else [value]
