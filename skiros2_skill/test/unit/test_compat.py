"""The import paths and names skill libraries written for the original SkiROS2 use (reference §3.1)."""

import importlib


def test_skill_module_reexports_what_libraries_import():
    skill = importlib.import_module("skiros2_skill.core.skill")
    for name in ("SkillDescription", "SkillBase", "SkillWrapper", "State", "ParamOptions", "ParamTypes", "Element",
                 "Serial", "SerialStar", "Sequential", "Selector", "SelectorStar", "ParallelFf", "ParallelFs",
                 "NoFail", "RetryOnFail", "FailureIsSuccess", "SuccessIsFailure", "Inverter", "Timeout", "Root",
                 "Skill", "SkillInterface", "NoProcessor", "PrimitiveBase", "SkillCore", "Param", "ParamHandler"):
        assert hasattr(skill, name), name
    namespace = {}
    exec("from skiros2_skill.core.skill import *", namespace)  # noqa: S102 - what libraries do
    for name in ("SkillDescription", "SkillBase", "State", "ParamOptions", "ParamTypes", "Element", "SerialStar",
                 "ParallelFf", "NoFail"):
        assert name in namespace, name


def test_processors_module_is_the_canonical_location():
    processors = importlib.import_module("skiros2_skill.core.processors")
    skill = importlib.import_module("skiros2_skill.core.skill")
    assert skill.SerialStar is processors.SerialStar and skill.Sequential is processors.Sequential
    assert issubclass(processors.Sequential, processors.SerialStar)


def test_same_enums_as_skiros2_common():
    from skiros2_common.core.abstract_skill import ParamOptions, State
    from skiros2_common.core.params import ParamTypes
    from skiros2_skill.core import skill

    assert skill.State is State and skill.ParamOptions is ParamOptions and skill.ParamTypes is ParamTypes
    assert [s.value for s in (State.Success, State.Failure, State.Running, State.Idle)] == [1, 2, 3, 4]
