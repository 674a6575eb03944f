"""SkillDescription and SkillCore (reference §3.2, §3.4, §3.6, §3.9, §5.2)."""

import threading

import pytest

import skiros2_common.core.conditions as cond
from skiros2_common.core.abstract_skill import ParamOptions, SkillCore, SkillDescription, State
from skiros2_common.core.params import ParamHandler, ParamTypes
from skiros2_common.core.world_element import Element


class Pick(SkillDescription):
    def createDescription(self):
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Required, [ParamOptions.Lock])
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Required,
                      [ParamOptions.RespectType, ParamOptions.Consume])
        self.addParam("Out", Element("skiros:Product"), ParamTypes.Optional, [ParamOptions.Unspecify])
        self.addParam("Extra", Element("skiros:Product"), ParamTypes.Optional, [ParamOptions.Output])
        self.addParam("Speed", 0.5, ParamTypes.Optional, [ParamOptions.Lock, ParamOptions.Consume])
        self.addParam("Name", "turtle1", ParamTypes.Required, "The turtle name")   # as turtlesim does
        self.addPreCondition(self.getRelationCond("ArmFree", "skiros:contain", "Arm", "Object", False))


class WithRobot(SkillDescription):
    def createDescription(self):
        self.addParam("Robot", Element("cora:Robot"), ParamTypes.Required)


def describe(conditions):
    out = []
    for c in conditions:
        item = [type(c).__name__, c.label, c.getKeys(), c.desired_state]
        if isinstance(c, cond.ConditionProperty):
            item += [c.owl_label, c.operator, c.value]
        if isinstance(c, cond.ConditionOnType):
            item += [c.value]
        out.append(tuple(item))
    return out


# --- enums ----------------------------------------------------------------------------------------
def test_enums():
    assert [(s.name, s.value) for s in State] == [("Success", 1), ("Failure", 2), ("Running", 3), ("Idle", 4),
                                                  ("Uninitialized", 5)]
    assert [(o.name, o.value) for o in ParamOptions] == [("Consume", 1), ("Output", 2), ("Unspecify", 3),
                                                         ("Lock", 4), ("RespectType", 5)]


# --- SkillDescription -----------------------------------------------------------------------------
def test_type_label_and_implicit_robot():
    d = Pick()
    assert d.type == "skiros:Pick" and d.label == ""
    assert list(d.params.keys()) == ["Arm", "Object", "Out", "Extra", "Speed", "Name", "Robot"]
    robot = d.params["Robot"]
    assert robot.paramType is ParamTypes.Inferred
    assert isinstance(robot.value, Element) and robot.value.type == "sumo:Agent" and robot.value.isAbstract()
    assert d.wmi is None
    assert isinstance(d.params, ParamHandler)


def test_existing_robot_param_is_kept():
    d = WithRobot()
    assert list(d.params.keys()) == ["Robot"]
    assert d.params["Robot"].value.type == "cora:Robot" and d.params["Robot"].paramType is ParamTypes.Required


def test_param_options_add_conditions():
    _, _, pre, hold, post = Pick().getDescription()
    assert describe(pre) == [
        ("ConditionProperty", "ArmIdle", ["Arm"], True, "skiros:StateProperty", "=", "Idle"),
        ("ConditionOnType", "ObjectOfType", ["Object"], True, "skiros:Product"),
        ("ConditionRelation", "ArmFree", ["Arm", "Object"], False),
    ]
    assert describe(hold) == [("ConditionProperty", "ArmBusy", ["Arm"], False, "skiros:StateProperty", "=", "Idle")]
    assert describe(post) == [
        ("ConditionProperty", "ArmIdle", ["Arm"], True, "skiros:StateProperty", "=", "Idle"),
        ("ConditionGenerate", "ConsumeObject", ["Object"], False),
        ("ConditionIsSpecified", "UnsetOut", ["Out"], False),
    ]


def test_description_string_given_as_options():
    d = Pick()
    assert d.params["Name"].value == "turtle1"
    assert d.params["Name"].description == "The turtle name"
    assert d.paramOptions("Name") == []


def test_single_option_without_a_list():
    class One(SkillDescription):
        def createDescription(self):
            self.addParam("Obj", Element("skiros:Product"), ParamTypes.Required, ParamOptions.Consume)
    assert describe(One()._post_conditions) == [("ConditionGenerate", "ConsumeObj", ["Obj"], False)]


def test_options_apply_to_a_list_of_element_templates():
    class Many(SkillDescription):
        def createDescription(self):
            self.addParam("Objs", [Element("skiros:Product"), Element("skiros:Product")], ParamTypes.Required,
                          [ParamOptions.RespectType])
    assert describe(Many()._pre_conditions) == [("ConditionOnType", "ObjsOfType", ["Objs"], True, "skiros:Product")]


def test_addParam_description_keyword_and_options_recorded():
    class D(SkillDescription):
        def createDescription(self):
            self.addParam("X", 1.0, ParamTypes.Required, description="a number")
            self.addParam("Y", Element("skiros:Product"), ParamTypes.Required, [ParamOptions.Output])
    d = D()
    assert d.params["X"].description == "a number"
    assert d.paramOptions("Y") == [ParamOptions.Output]
    assert d.getDescription()[2:] == ([], [], [])


@pytest.mark.parametrize("factory,args,cls,keys", [
    ("getRelationCond", ("c", "skiros:contain", "A", "B", True), cond.ConditionRelation, ["A", "B"]),
    ("getAbstractRelationCond", ("c", "skiros:contain", "A", "B", False), cond.AbstractConditionRelation, ["A", "B"]),
    ("getPropCond", ("c", "skiros:Size", "A", ">", 2, True), cond.ConditionProperty, ["A"]),
    ("getHasPropCond", ("c", "skiros:Size", "A", False), cond.ConditionHasProperty, ["A"]),
    ("getIsSpecifiedCond", ("c", "A", True), cond.ConditionIsSpecified, ["A"]),
    ("getGenerateCond", ("c", "A", False), cond.ConditionGenerate, ["A"]),
    ("getOnTypeCond", ("c", "A", "skiros:Product"), cond.ConditionOnType, ["A"]),
])
def test_condition_factories(factory, args, cls, keys):
    c = getattr(Pick(), factory)(*args)
    assert type(c) is cls and c.label == "c" and c.getKeys() == keys
    if cls not in (cond.ConditionIsSpecified, cond.ConditionGenerate, cond.ConditionOnType):
        assert c.owl_label == args[1]
    if cls is cond.ConditionProperty:
        assert (c.operator, c.value, c.desired_state) == (">", 2, True)
    if cls is cond.ConditionOnType:
        assert c.value == "skiros:Product"


def test_or_factory():
    c = Pick().getOrCond(False)
    assert type(c) is cond.ConditionOr and c.desired_state is False
    c.addCondition(cond.ConditionIsSpecified("s", "A", True))
    assert c.getKeys() == ["A"]


def test_add_conditions():
    d = SkillDescription()
    a, b, c = (cond.ConditionIsSpecified(n, "Robot", True) for n in "abc")
    d.addPreCondition(a)
    d.addHoldCondition(b)
    d.addPostCondition(c)
    assert d.getDescription()[2:] == ([a], [b], [c])


def test_generateDefConditions():
    d = Pick()
    d.generateDefConditions()
    d.generateDefConditions()   # idempotent
    post = describe(d._post_conditions)
    assert ("ConditionGenerate", "HasExtra", ["Extra"], True) in post
    assert post.count(("ConditionGenerate", "HasExtra", ["Extra"], True)) == 1
    assert not any(p[1] == "HasOut" for p in post)     # conflicts with UnsetOut
    assert not any(p[1] == "HasSpeed" for p in post)   # not an Element param
    assert not any(p[1] in ("HasObject", "HasArm", "HasRobot") for p in post)   # not Optional


def test_generateDefConditions_skips_equal_conditions():
    class D(SkillDescription):
        def createDescription(self):
            self.addParam("Made", Element("skiros:Product"), ParamTypes.Optional)
            self.addPostCondition(self.getGenerateCond("Produces", "Made", True))
    d = D()
    d.generateDefConditions()
    assert [c.label for c in d._post_conditions] == ["Produces"]


def test_getDescription_and_setDescription():
    d = Pick()
    stype, params, pre, hold, post = d.getDescription()
    assert stype == "skiros:Pick" and params is d.params
    other = SkillDescription()
    other.setDescription(stype, params, pre, hold, post)
    assert other.type == "skiros:Pick" and other.params is params
    assert other.getDescription()[2:] == (pre, hold, post)


def test_modified_and_output_params():
    d = Pick()
    assert d.getModifiedParams() == {}
    d.params.specify("Speed", 1.0)
    d.params.specify("Object", Element("skiros:Product", "", "skiros:Product-1"))
    assert sorted(d.getModifiedParams()) == ["Object", "Speed"]
    assert list(d.getOutputParams()) == ["Out", "Extra", "Speed"]


def test_printInfo_and_printConditions():
    d = Pick()
    assert d.printInfo() == "skiros:Pick:" and repr(d) == "skiros:Pick:"
    text = d.printInfo(verbose=True)
    assert "Speed:[0.5]" in text and "[ArmFree] Arm-skiros:contain-Object (False)" in text
    lines = d.printConditions().splitlines()
    assert lines[0].startswith("Pre: [ArmIdle]") and any(line.startswith("Hold: [ArmBusy]") for line in lines)
    assert lines[-1].startswith("Post: [UnsetOut]")


def test_available_for_planning():
    d = Pick()
    assert d.available_for_planning
    d.setAvailableForPlanning(False)
    assert not d.available_for_planning
    assert d.toElement().getProperty("skiros:AvailableForPlanning").value is False


def test_toElement():
    d = Pick()
    d.label = "pick_impl"
    d.params.specify("Arm", Element("rparts:ArmDevice", "arm", "rparts:ArmDevice-4"))
    e = d.toElement()
    assert e.type == "skiros:Pick" and e.label == "pick_impl" and e.isAbstract()
    local = e._local_relations
    assert all(r["src"] == "-1" for r in local)
    params = {r["dst"].label: r["dst"] for r in local if r["type"] == "skiros:hasParam"}
    assert sorted(params) == ["Arm", "Extra", "Object", "Out", "Robot"]      # Element params only
    arm = params["Arm"]
    assert arm.type == "skiros:Parameter"
    assert arm.getProperty("skiros:DataType").value == "rparts:ArmDevice"
    assert arm.getProperty("skiros:ParameterType").value == 0
    assert arm.hasRelation("-1", "skiros:hasValue", "rparts:ArmDevice-4")
    assert params["Robot"].getProperty("skiros:ParameterType").value == 2
    kinds = [(r["type"], r["dst"].type, r["dst"].label) for r in local if r["type"] != "skiros:hasParam"]
    assert kinds == [
        ("skiros:hasPreCondition", "skiros:ConditionProperty", "ArmIdle"),
        ("skiros:hasPreCondition", "skiros:ConditionOnType", "ObjectOfType"),
        ("skiros:hasPreCondition", "skiros:ConditionRelation", "ArmFree"),
        ("skiros:hasHoldCondition", "skiros:ConditionProperty", "ArmBusy"),
        ("skiros:hasPostCondition", "skiros:ConditionProperty", "ArmIdle"),
        ("skiros:hasPostCondition", "skiros:ConditionGenerate", "ConsumeObject"),
        ("skiros:hasPostCondition", "skiros:ConditionIsSpecified", "UnsetOut"),
    ]


# --- SkillCore ------------------------------------------------------------------------------------
class Duration(SkillDescription):
    def createDescription(self):
        self.addParam("Duration", 1.0, ParamTypes.Required)
        self.addParam("Count", int, ParamTypes.Optional)
        self.addParam("Obj", Element("skiros:Product"), ParamTypes.Required)
        self.addPreCondition(self.getIsSpecifiedCond("ObjSet", "Obj", True))
        self.addHoldCondition(self.getHasPropCond("ObjSized", "skiros:Size", "Obj", True))
        self.addPostCondition(self.getIsSpecifiedCond("ObjGone", "Obj", False))


class core_skill(SkillCore):
    def __init__(self, start_ok=True, end_ok=True, preempt_state=None):
        super().__init__()
        self.start_ok, self.end_ok, self.preempt_state = start_ok, end_ok, preempt_state
        self.calls = []

    def createDescription(self):
        self.setDescription(Duration(), self.__class__.__name__)

    def onReset(self):
        self.calls.append("reset")

    def onStart(self):
        self.calls.append("start")
        return self.start_ok if self.start_ok is not None else self.startError("cannot start", 7)

    def onPreempt(self):
        self.calls.append("preempt")
        return super().onPreempt() if self.preempt_state is None else self.preempt_state

    def onEnd(self):
        self.calls.append("end")
        return self.end_ok


@pytest.fixture
def skill():
    s = core_skill()
    s.createDescription()
    return s


def test_ids_are_unique_and_increasing():
    a, b = core_skill(), core_skill()
    assert isinstance(a.id, int) and b.id > a.id


def test_initial_state_and_setDescription(skill):
    assert core_skill().state is State.Uninitialized
    assert skill.type == "skiros:Duration" and skill.label == "core_skill"
    assert isinstance(skill.description, Duration)
    assert list(skill.params.keys()) == ["Duration", "Count", "Obj", "Robot"]
    assert skill.params["Duration"] is not skill.description.params["Duration"]
    skill.params.specify("Duration", 3.0)                     # rebinds: the description keeps its value
    assert skill.description.params.getParamValue("Duration") == 1.0
    skill._pre_conditions[0].remap("Obj", "Other")             # conditions are copies
    assert skill.description._pre_conditions[0].getKeys() == ["Obj"]
    assert [c.label for c in skill._hold_conditions] == ["ObjSized"]


def test_setDescription_label_defaults_to_description_label():
    d = Duration()
    d.label = "from_description"
    s = core_skill()
    s.setDescription(d)
    assert s.label == "from_description"


def test_specify_helpers(skill):
    skill.specifyParam("Count", 4)
    assert skill.params.getParamValue("Count") == 4
    skill.specifyParamDefault("Duration", 2.0)
    assert skill.params["Duration"].defaults == [2.0]
    bb = ParamHandler()
    bb.addParam("Duration", 9.0, ParamTypes.Required)
    bb.addParam("Count", 5, ParamTypes.Optional)
    skill.specifyParams(bb)                      # keep_default=True by default
    assert skill.params.getParamValue("Duration") == 2.0 and skill.params.getParamValue("Count") == 5
    skill.specifyParams(bb, False)
    assert skill.params.getParamValue("Duration") == 9.0
    skill.specifyParamsDefault(bb)
    assert skill.params["Count"].defaults == [5]


def test_reset(skill):
    skill.params.specify("Duration", 5.0)
    skill.step("x")
    skill.reset()
    assert skill.calls == ["reset"]
    assert skill.state is State.Idle and skill.hasState(State.Idle) and skill.getState() is State.Idle
    assert (skill.progress_msg, skill.progress_code) == ("", 0)
    assert skill.params.getParamValue("Duration") == 1.0


def test_start_success(skill):
    skill.reset()
    assert skill.start() is State.Running
    assert skill.calls == ["reset", "start"]
    assert (skill.progress_msg, skill.progress_code) == ("Start", 0)
    assert skill.progress_time >= 0.0


def test_start_with_params_overwrites_defaults(skill):
    skill.reset()
    bb = ParamHandler()
    bb.addParam("Duration", 9.0, ParamTypes.Required)
    skill.start(bb)
    assert skill.params.getParamValue("Duration") == 9.0


def test_start_failure(skill):
    skill.start_ok = False
    skill.reset()
    assert skill.start() is State.Failure
    assert skill.state is State.Failure


def test_startError(skill):
    skill.start_ok = None   # onStart returns self.startError("cannot start", 7)
    skill.reset()
    assert skill.start() is State.Failure
    assert (skill.progress_msg, skill.progress_code) == ("cannot start", -7)
    assert skill.startError("again", -3) is False and skill.progress_code == -3


def test_step_success_fail_codes(skill):
    skill.reset()
    skill.start()
    assert skill.step("one") is State.Running and skill.progress_code == 1 and skill.progress_msg == "one"
    assert skill.step() is State.Running and skill.progress_code == 2
    assert skill.success("done") is State.Success and skill.progress_code == 3 and skill.progress_msg == "done"
    assert skill.fail("bad", 5) is State.Failure and skill.progress_code == -5
    assert skill.fail("bad", -6) is State.Failure and skill.progress_code == -6
    assert skill.progress_msg == "bad"


@pytest.mark.parametrize("call", [lambda s: s.step(3), lambda s: s.success(None), lambda s: s.fail(1, 1),
                                  lambda s: s.fail("m", "1"), lambda s: s.startError("m", 1.5)])
def test_return_helpers_assert_argument_types(skill, call):
    with pytest.raises(AssertionError):
        call(skill)


def test_preempt_running(skill):
    skill.reset()
    skill.start()
    assert skill.preempt() is State.Failure
    assert skill.calls[-2:] == ["preempt", "end"]
    assert (skill.progress_msg, skill.progress_code) == ("Preempted", -1)


def test_preempt_state_from_onPreempt_and_onEnd_false(skill):
    skill.preempt_state = State.Success
    skill.reset()
    skill.start()
    assert skill.preempt() is State.Success
    skill.end_ok = False
    skill.start()
    assert skill.preempt() is State.Failure


def test_preempt_when_not_running_does_nothing(skill):
    skill.reset()
    assert skill.preempt() is State.Idle
    assert skill.calls == ["reset"]


def test_checkPreCond(skill):
    skill.reset()
    assert skill.checkPreCond() == ["Obj"]
    assert skill.progress_code == -1 and "[ObjSet]" in skill.progress_msg
    skill.params.specify("Obj", Element("skiros:Product", "", "skiros:Product-1"))
    skill._setProgress("", 0)
    assert skill.checkPreCond(verbose=True) == []
    assert skill.progress_code == 0


def test_checkHoldCond_and_checkPostCond(skill):
    skill.reset()
    skill.params.specify("Obj", Element("skiros:Product", "", "skiros:Product-1"))
    assert skill.checkHoldCond() == ["Obj"]
    assert skill.progress_code == -2 and "[ObjSized]" in skill.progress_msg
    skill.params.getParamValue("Obj").setProperty("skiros:Size", 1.0)
    assert skill.checkHoldCond() == []
    failed = skill.checkPostCond()
    assert failed == ["Obj"] and skill.progress_code < 0
    skill.params["Obj"].unset()
    assert skill.checkPostCond() == []


def test_waitState(skill):
    skill.reset()
    assert skill.waitState(State.Idle, timeout=0.01)
    assert not skill.waitState(State.Running, timeout=0.01)
    assert skill.waitState(State.Running, isset=False, timeout=0.01)
    t = threading.Timer(0.05, skill.start)
    t.start()
    assert skill.waitState(State.Running, timeout=5.0)
    t.join()


def test_expand_on_start_default(skill):
    assert skill.expand_on_start is False


def test_the_public_accessors_the_engine_uses():
    """state, progress and the conditions are public; the setters are those of the original's private fields."""
    core = SkillCore()
    core.setDescription(Pick(), "pick")
    assert core.pre_conditions is core._pre_conditions and core.hold_conditions is core._hold_conditions
    assert core.post_conditions is core._post_conditions and core.param_options is core._param_options
    assert [type(c).__name__ for c in core.hold_conditions] == ["ConditionProperty"]
    reached = []
    waiter = threading.Thread(target=lambda: reached.append(core.waitState(State.Failure, timeout=5.0)))
    waiter.start()
    core.state = State.Failure  # wakes waitState, as _setState does
    waiter.join(5.0)
    assert reached == [True] and core.state is State.Failure
    core.progress_msg, core.progress_code = 42, -3
    assert (core.progress_msg, core.progress_code) == ("42", -3)
    assert core.wmi is None
    core.wmi = "a world model"
    assert core.wmi == "a world model"
    core.expand_on_start = 1
    assert core._expand_on_start is True and core.expand_on_start is True
