"""PrimitiveBase: init, tick, onEnd and the world-model auto-sync of Element params (reference §3.6)."""

import time

import pytest

from skiros2_common.core.abstract_skill import SkillDescription, State
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.world_element import Element


class Move(SkillDescription):
    def createDescription(self):
        self.addParam("Target", Element("skiros:Location"), ParamTypes.Required)
        self.addParam("Made", Element("skiros:Product"), ParamTypes.Optional)
        self.addParam("Steps", 2, ParamTypes.Required)


class move(PrimitiveBase):
    """Runs the functions in ``self.script`` one per tick; each returns the tick's result."""

    def __init__(self, init_result=True, end_result=True):
        super().__init__()
        self.init_result, self.end_result = init_result, end_result
        self.script = []
        self.calls = []

    def createDescription(self):
        self.setDescription(Move(), self.__class__.__name__)

    def modifyDescription(self, skill):
        self.calls.append(("modifyDescription", skill))

    def onInit(self):
        self.calls.append("onInit")
        return self.init_result

    def onStart(self):
        self.calls.append("onStart")
        return True

    def execute(self):
        self.calls.append("execute")
        return self.script.pop(0)(self)

    def onEnd(self):
        self.calls.append("onEnd")
        return self.end_result


def loc(n):
    return Element("skiros:Location", f"loc{n}", f"skiros:Location-{n}")


@pytest.fixture
def wmi(fake_wmi):
    return fake_wmi()


@pytest.fixture
def prim(wmi):
    p = move()
    assert p.init(wmi) is True
    p.reset()
    return p


def started(p, **values):
    for k, v in values.items():
        p.params.specify(k, v)
    p.start()
    return p


# --- init ----------------------------------------------------------------------------------------
def test_init_builds_the_description(wmi):
    p = move()
    assert p.init(wmi) is True
    assert p.wmi is wmi
    assert p.type == "skiros:Move" and p.label == "move"
    assert list(p.params.keys()) == ["Target", "Made", "Steps", "Robot"]
    assert [c.label for c in p._post_conditions] == ["HasMade"]     # generateDefConditions ran
    assert p.calls == [("modifyDescription", p), "onInit"]
    assert p.state is State.Idle


def test_init_refused_by_onInit(wmi):
    assert move(init_result=False).init(wmi) is False


def test_init_default_onInit_accepts(wmi):
    class plain(PrimitiveBase):
        def createDescription(self):
            self.setDescription(Move(), "plain")
    assert plain().init(wmi) is True


# --- tick ----------------------------------------------------------------------------------------
def test_tick_requires_running(prim, errors):
    prim.script = [lambda s: s.success()]
    assert prim.tick() is State.Failure
    assert "execute" not in prim.calls
    assert errors()
    assert prim.state is State.Idle


def test_tick_running_then_success_calls_onEnd_once(prim):
    started(prim)
    prim.script = [lambda s: s.step("moving"), lambda s: s.success("there")]
    assert prim.tick() is State.Running
    assert prim.progress_code == 1 and prim.progress_msg == "moving"
    assert "onEnd" not in prim.calls
    assert prim.tick() is State.Success
    assert prim.state is State.Success and prim.progress_code == 2
    assert prim.calls.count("onEnd") == 1
    assert prim.calls[-2:] == ["execute", "onEnd"]


def test_tick_failure_calls_onEnd(prim):
    started(prim)
    prim.script = [lambda s: s.fail("blocked", 3)]
    assert prim.tick() is State.Failure
    assert prim.progress_code == -3 and prim.calls[-1] == "onEnd"


def test_onEnd_false_turns_success_into_failure(wmi):
    p = move(end_result=False)
    p.init(wmi)
    p.reset()
    started(p)
    p.script = [lambda s: s.success()]
    assert p.tick() is State.Failure
    assert p.state is State.Failure


@pytest.mark.parametrize("bad", [True, None, "Success", 1])
def test_execute_returning_a_non_state_raises(prim, bad):
    started(prim)
    prim.script = [lambda s: bad]
    with pytest.raises(ValueError, match="State"):
        prim.tick()


def test_progress_period_measures_ticks(prim):
    started(prim)
    prim.script = [lambda s: (time.sleep(0.01), s.step())[1]] * 2
    prim.tick()
    prim.tick()
    assert 0.009 <= prim.progress_period < 1.0
    assert prim.progress_time >= 0.02


def test_preempt_calls_onEnd(prim):
    started(prim)
    assert prim.preempt() is State.Failure
    assert prim.calls[-1] == "onEnd"


# --- auto-sync -----------------------------------------------------------------------------------
def test_changed_element_with_id_is_updated(prim, wmi):
    started(prim, Target=loc(1))
    new = loc(2)
    prim.script = [lambda s: (s.params["Target"].setValue(new), s.step())[1]]
    prim.tick()
    assert wmi.calls_of("update_element") == [(new,)]
    assert wmi.calls_of("add_element") == []


def test_element_changed_in_place_is_updated(prim, wmi):
    target = loc(1)
    started(prim, Target=target)
    prim.script = [lambda s: (s.params["Target"].value.setProperty("skiros:Visited", True), s.success())[1]]
    prim.tick()
    assert wmi.calls_of("update_element") == [(target,)]


def test_property_of_a_held_element_changed_is_updated(prim, wmi):
    target = loc(1)
    target.setProperty("skiros:Size", 1.0)
    started(prim, Target=target)
    prim.script = [lambda s: (s.params["Target"].value.getProperty("skiros:Size").setValue(2.0), s.step())[1]]
    prim.tick()
    assert wmi.calls_of("update_element") == [(target,)]


def test_unchanged_params_are_not_synced(prim, wmi):
    started(prim, Target=loc(1))   # set before the tick: not a change of this tick
    prim.script = [lambda s: s.step(), lambda s: (s.params["Steps"].setValue(5), s.success())[1]]
    prim.tick()
    prim.tick()
    assert wmi.calls == []


def test_abstract_values_are_added_and_replaced(prim, wmi):
    started(prim, Made=Element("skiros:Product", "", "skiros:Product-7"))
    made = prim.params["Made"]
    holder_view = made.values         # the shared list: the replacement is seen by every holder
    fresh = Element("skiros:Product", "new part")
    prim.script = [lambda s: (s.params["Made"].addValue(fresh), s.success())[1]]
    prim.tick()
    assert [e.id for (e,) in wmi.calls_of("update_element")] == ["skiros:Product-7"]
    assert wmi.calls_of("add_element") == [(fresh,)]
    assert [e.id for e in made.values] == ["skiros:Product-7", "skiros:Product-100"]
    assert made.values[1] is not fresh and made.values[1].label == "new part"
    assert holder_view is made.values


def test_first_value_without_id_is_left_alone(prim, wmi):
    started(prim)
    prim.script = [lambda s: (s.params["Made"].setValue(Element("skiros:Product", "abstract")), s.step())[1]]
    prim.tick()
    assert wmi.calls == []
    assert prim.params["Made"].value.id == ""


def test_fast_changes_are_always_seen(prim, wmi):
    started(prim, Target=loc(1))
    n = 300
    prim.script = [lambda s: (s.params["Target"].setValue(loc(2)), s.step())[1]] * n
    for _ in range(n):
        prim.tick()
    assert len(wmi.calls_of("update_element")) == n


def test_no_world_model_no_sync():
    p = move()
    p.init(None)
    p.reset()
    started(p, Target=loc(1))
    p.script = [lambda s: (s.params["Target"].setValue(loc(2)), s.success())[1]]
    assert p.tick() is State.Success
