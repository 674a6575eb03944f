"""Compatibility module: the original SkiROS2 kept the instanciator here (``skill_utils.SkillInstanciator``)."""

from .instanciator import SkillInstanciator  # noqa: F401
