"""The ROS side without a ROS master: progress encoding (byte-identical to genpy) and decoding (equal to genpy's),
SkillHolder serialization,
the SkillManager (core) on the in-process world model, the CLI's value parsing."""

import io
import json
import os
import sys
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
for _path in (os.path.join(HERE, "lib"), os.path.join(HERE, "..", "lib")):  # this folder's library, local_wmi
    if _path not in sys.path:
        sys.path.insert(0, _path)


@pytest.fixture
def local_wmi():
    from local_wmi import LocalWorldModelInterface  # the engine tests' in-process world model (test/lib)

    wmi = LocalWorldModelInterface()
    wmi.robot = wmi.add("cora:Robot", "skiros:test_robot", {"skiros:SkillMgr": "/test_robot"})
    return wmi


@pytest.fixture
def manager(local_wmi, monkeypatch):
    """A SkillManager on the in-process world model (a real one: skill classes and elements are registered)."""
    from skiros2_skill.core.skill_manager import SkillManager

    sm = SkillManager("skiros", "skiros:test_robot", False, wmi=local_wmi, node_name="/test_robot", tick_rate=50)
    sm.load_skills("skiros2_skill_ros_test_lib")
    for name in ("spin", "hold", "put", "report", "bench_tree", "who_am_i", "boom"):
        sm.add_skill(name)
    yield sm
    sm.shutdown(remove_skills=False)


def holder(sm, name, **values):
    h = sm.skills[name].copy()
    for k, v in values.items():
        h.ph[k].value = v
    return h


# --- progress encoding ---------------------------------------------------------------------------
def test_the_progress_encoder_writes_the_bytes_genpy_writes(manager):
    import skiros2_msgs.msg as msgs
    from skiros2_skill.ros.progress import ProgressEncoder, RawTreeProgress, snapshot_to_msg, tree_progress

    tid = manager.add_task([holder(manager, "bench_tree", Groups=2, Width=3), holder(manager, "hold")])
    task = manager.tasks[tid]
    encoder = ProgressEncoder("/test_robot")
    for _ in range(4):  # before the first tick, then running; the cache of constant fields is reused
        snapshot = task.snapshot()
        reference = io.BytesIO()
        snapshot_to_msg(snapshot, "/test_robot").serialize(reference)
        assert encoder.encode_snapshot(snapshot) == reference.getvalue()
        task.tick_once()
        task.tick()
    decoded = msgs.TreeProgress().deserialize(encoder.encode(task))
    assert [p.label for p in decoded.progress][:3] == [f"task_{tid}", "bench_tree", "|ff|"]
    assert len(decoded.progress) == 2 + 2 * 4 + 1 and decoded.progress[0].parent_id == -1
    assert all(p.task_id == tid and p.robot == "/test_robot" for p in decoded.progress)
    assert decoded.progress[1].state == 3 and decoded.progress[1].progress_code >= 0
    out = io.BytesIO()
    RawTreeProgress(b"\x00\x00\x00\x00").serialize(out)
    assert msgs.TreeProgress().deserialize(out.getvalue()).progress == []
    with_params = tree_progress(task, "/test_robot", with_params=True)
    assert any(p.params for p in with_params.progress)


def _serialized(msg):
    out = io.BytesIO()
    msg.serialize(out)
    return out.getvalue()


def _decoded_both_ways(data):
    """(genpy's TreeProgress, the DecodedTreeProgress decoder's) of the same bytes."""
    import skiros2_msgs.msg as msgs
    from skiros2_skill.ros.progress import DecodedTreeProgress

    return msgs.TreeProgress().deserialize(data), DecodedTreeProgress().deserialize(data)


def _assert_same_fields(reference, decoded):
    import skiros2_msgs.msg as msgs

    assert type(decoded) is msgs.TreeProgress
    assert len(decoded.progress) == len(reference.progress)
    for ref, got in zip(reference.progress, decoded.progress, strict=True):
        assert type(got) is msgs.SkillProgress
        for field in msgs.SkillProgress.__slots__:
            if field == "params":
                assert [type(p) for p in got.params] == [msgs.Param] * len(ref.params)
                assert [p.param for p in got.params] == [p.param for p in ref.params]
                assert isinstance(got.params, list)
            else:
                assert getattr(got, field) == getattr(ref, field), field
                assert type(getattr(got, field)) is type(getattr(ref, field)), field
    assert decoded == reference and str(decoded) == str(reference)


def test_the_progress_decoder_gives_what_genpy_gives_for_a_real_task(manager):
    from skiros2_skill.ros.progress import ProgressEncoder, tree_progress

    tid = manager.add_task([holder(manager, "bench_tree", Groups=2, Width=3), holder(manager, "hold")])
    task = manager.tasks[tid]
    encoder = ProgressEncoder("/test_robot")
    for _ in range(4):  # before the first tick, then running: the constant parts come from the cache
        reference, decoded = _decoded_both_ways(encoder.encode(task))
        _assert_same_fields(reference, decoded)
        assert decoded.progress[0].task_id == tid and decoded.progress[0].parent_id == -1
        task.tick_once()
        task.tick()
    with_params = _serialized(tree_progress(task, "/test_robot", with_params=True))
    reference, decoded = _decoded_both_ways(with_params)
    assert any(p.params for p in decoded.progress)
    _assert_same_fields(reference, decoded)
    # the decoded messages are independent: changing one changes no later one
    decoded.progress[1].params.clear()
    decoded.progress[1].label = "changed"
    again = _decoded_both_ways(with_params)[1]
    assert again.progress[1].params and again.progress[1].label == reference.progress[1].label


def test_the_progress_decoder_gives_what_genpy_gives_for_random_messages():
    import random

    import skiros2_msgs.msg as msgs

    rng = random.Random(7)
    alphabet = "abc/_:|- éü→漢字🤖\"'\n"

    def text():
        return "".join(rng.choice(alphabet) for _ in range(rng.randrange(0, 12)))

    def node():
        return msgs.SkillProgress(
            text(), rng.randint(-32768, 32767), rng.randint(-32768, 32767), text(), rng.randint(-32768, 32767),
            text(), text(), [msgs.Param(text()) for _ in range(rng.choice((0, 0, 1, 3)))], text(), rng.randint(0, 5),
            rng.randint(-32768, 32767), rng.uniform(-1e6, 1e6), rng.choice((0.0, -0.0, 1e-40, 3.4e38, 0.1)), text())

    messages = [msgs.TreeProgress(progress=[])] + [msgs.TreeProgress(progress=[node() for _ in range(rng.randrange(1, 9))])
                                                   for _ in range(200)]
    for msg in messages * 2:   # the second round decodes from the cache
        _assert_same_fields(*_decoded_both_ways(_serialized(msg)))


def test_the_progress_decoder_replaces_bad_utf8_and_rejects_short_buffers():
    import genpy

    import skiros2_msgs.msg as msgs

    data = _serialized(msgs.TreeProgress(progress=[msgs.SkillProgress(label="xy", progress_message="ok")]))
    bad = data.replace(b"xy", b"\xff\xfe")
    reference, decoded = _decoded_both_ways(bad)
    assert decoded.progress[0].label == reference.progress[0].label == "\ufffd\ufffd"
    for cut in (3, 10, len(data) - 1):
        with pytest.raises(genpy.DeserializationError):
            _decoded_both_ways(data[:cut])[1]


def test_the_progress_decoder_cache_is_bounded():
    import skiros2_msgs.msg as msgs
    from skiros2_skill.ros.progress import ProgressDecoder

    decoder = ProgressDecoder(limit=50)
    sizes = []
    for i in range(500):
        msg = msgs.TreeProgress(progress=[msgs.SkillProgress(task_id=i, id=k, label=f"n{k}") for k in range(3)])
        nodes = decoder.decode(_serialized(msg))
        assert [(p.task_id, p.id, p.label) for p in nodes] == [(i, k, f"n{k}") for k in range(3)]
        sizes.append(len(decoder))
    assert max(sizes) <= 50 + 3 and sizes[-1] >= 3


def test_i16_wraps_ids_into_the_message_range():
    from skiros2_skill.ros.progress import i16

    assert [i16(x) for x in (0, 32767, -1, 32768, 65535 + 5)] == [0, 32767, -1, -32768, 4]


# --- SkillHolder ---------------------------------------------------------------------------------
def test_skill_holder_json_and_message_round_trip():
    from skiros2_common.core.params import Param, ParamTypes
    from skiros2_common.core.world_element import Element
    from skiros2_skill.ros.utils import DeserializationError, SkillHolder, deserialize_skill, holder_from_msg

    obj = Element("skiros:Product", "cup", "skiros:Product-3")
    leaf = SkillHolder("/test_robot", "skiros:Pick", "pick", {
        "Object": Param("Object", "what", obj, ParamTypes.Required),
        "Force": Param("Force", "", 2.5, ParamTypes.Optional),
        "Out": Param("Out", "", dict, ParamTypes.Optional)})
    plan = SkillHolder("", "Processor", "Sequential", children=[leaf, SkillHolder("/test_robot", "skiros:Wait", "wait")])
    text = plan.toJson()
    data = json.loads(text)
    assert set(data) == {"manager", "type", "name", "ph", "children"}
    assert data["children"][0]["ph"]["Force"] == {"key": "Force", "description": "", "specType": 1, "type": "float",
                                                  "values": [2.5]}
    again = deserialize_skill(text)
    assert again == plan and again.children[0].ph["Object"].value.id == "skiros:Product-3"
    assert again.children[0].ph["Out"].dataType() is dict and not again.children[0].ph["Out"].values
    assert deserialize_skill(data) == plan
    msg = leaf.toMsg()
    assert (msg.type, msg.name, len(msg.params)) == ("skiros:Pick", "pick", 3)
    assert holder_from_msg(msg, "/test_robot") == leaf
    copy = leaf.copy()
    copy.ph["Force"].value = 9.0
    assert leaf.ph["Force"].value == 2.5  # copies share nothing
    with pytest.raises(DeserializationError, match="not valid JSON"):
        deserialize_skill("{nope")
    with pytest.raises(DeserializationError, match="lacks the field 'name'"):
        deserialize_skill({"type": "x"})


def test_the_node_module_keeps_the_names_libraries_import():
    import skiros2_skill.ros.skill_manager as ros_manager
    import skiros2_skill.ros.utils as ros_utils
    from skiros2_common.core.utils import camelize
    from skiros2_skill.core import skill_holder, skill_manager, ticker

    assert ros_manager.camelize is camelize and camelize("skiros2_std_skills") == "Skiros2StdSkills"
    assert ros_manager.CommandError is skill_manager.CommandError
    assert ros_manager.SkillLoadError is skill_manager.SkillLoadError
    assert issubclass(ros_manager.SkillManager, skill_manager.SkillManager)
    assert ros_manager.Ticker is ticker.Ticker
    assert ros_utils.SkillHolder is skill_holder.SkillHolder
    assert ros_utils.deserialize_skill is skill_holder.deserialize_skill


# --- the SkillManager on the in-process world model ----------------------------------------------
def test_manager_registers_skills_and_their_class_chain(manager):
    assert list(manager.skills) == ["spin", "hold", "put", "report", "bench_tree", "who_am_i", "boom"]
    from skiros2_common.core.world_element import Element

    wmi = manager.wmi  # the class chain is in the (real, in-process) world model's ontology
    for cls, parent in (("skiros:Skiros2SkillRosTestLib", "skiros:Skill"),
                        ("skiros:Primitives", "skiros:Skiros2SkillRosTestLib"), ("skiros:Spin", "skiros:Primitives"),
                        ("skiros:BenchTree", "skiros:Compounds")):
        assert cls in wmi.get_sub_classes(parent), (cls, parent)
    registered = {e.label for e in wmi.resolve_elements(Element("skiros:Skill"))}
    assert {"spin", "hold", "bench_tree"} <= registered
    assert all(wmi.get_relations(manager.robot.id, "skiros:hasSkill", e.id)
               for e in wmi.resolve_elements(Element("skiros:Skill")))
    robot = manager.wmi.get_element(manager.robot.id)
    assert robot.getProperty("skiros:SkillMgr").value == "/test_robot"


def test_manager_runs_tasks_with_their_own_robot_and_blackboard(manager):
    ends = {}
    manager.observe_task_progress(lambda t: t.finished and ends.setdefault(t.id, t.message))
    a = manager.add_task([holder(manager, "put", Value=3), holder(manager, "hold", Ticks=5),
                          holder(manager, "report")], start=True)
    b = manager.add_task([holder(manager, "hold", Ticks=2), holder(manager, "report"),
                          holder(manager, "who_am_i")], start=True)
    assert manager.wait_task(a, 5.0).name == "Success" and manager.wait_task(b, 5.0).name == "Success"
    assert manager.tasks == {}
    assert ends[a] == "End" and ends[b] == "End"


def test_manager_preempt_pause_tick_once(manager):
    from skiros2_common.testing import wait_for

    tid = manager.add_task([holder(manager, "spin")], start=True)
    task = manager.tasks[tid]
    assert wait_for(lambda: task.ticks > 0)
    manager.pause(tid)
    time.sleep(0.05)                          # a tick already under way ends
    ticks = task.ticks
    time.sleep(0.1)
    assert task.ticks == ticks
    manager.tick_once(tid)
    assert wait_for(lambda: task.ticks == ticks + 1)
    time.sleep(0.1)
    assert task.ticks == ticks + 1
    manager.execute_task(tid)
    assert wait_for(lambda: task.ticks > ticks + 2)
    t0 = time.monotonic()
    assert manager.preempt_task(tid) == [tid]
    assert time.monotonic() - t0 < 1.0 and task.state.name == "Failure" and tid not in manager.tasks


def test_manager_refuses_bad_tasks_with_reasons(manager):
    from skiros2_common.core.params import Param, ParamTypes
    from skiros2_skill.core.skill_holder import SkillHolder
    from skiros2_skill.core.skill_manager import CommandError

    with pytest.raises(CommandError, match="no skills to start"):
        manager.add_task([])
    with pytest.raises(CommandError, match="no implementation 'nothing'"):
        manager.add_task([SkillHolder("", "skiros:Spin", "nothing")])
    with pytest.raises(CommandError, match="'Tics' is not a parameter of skiros:Hold:hold"):
        manager.add_task([SkillHolder("", "skiros:Hold", "hold", {"Tics": Param("Tics", "", 1, ParamTypes.Optional)})])
    with pytest.raises(CommandError, match="takes int, got str"):
        manager.add_task([SkillHolder("", "skiros:Hold", "hold", {"Ticks": Param("Ticks", "", "x", ParamTypes.Optional)})])
    with pytest.raises(CommandError, match="no task 31000"):
        manager.preempt_task(31000)


def test_manager_survives_an_exception_and_releases_node_ids(manager):
    from skiros2_common.core.abstract_skill import SkillCore

    tid = manager.add_task([holder(manager, "boom")], start=True)
    assert manager.wait_task(tid, 5.0).name == "Failure"
    before = len(SkillCore.gen_id._used)
    for _ in range(5):
        t = manager.add_task([holder(manager, "bench_tree", Groups=2, Width=2, Ticks=1)], start=True)
        assert manager.wait_task(t, 5.0).name == "Success"
    assert len(SkillCore.gen_id._used) <= before + 5  # only the task ids (roots) are kept for a while


def test_the_ticker_is_restarted_when_its_thread_dies(manager, caplog, monkeypatch):
    """The supervisor's last line of defence: an exception that kills the ticker thread itself (here a SystemExit
    out of its tick loop, outside any task's tick) costs a restart, with an error that says so; tasks run on.

    (The exception is raised by the loop the ticker calls, not raised into the thread asynchronously: landing at an
    arbitrary instruction, such an exception can leave the ticker's lock held by the dead thread.)"""
    ticker = manager.ticker
    table = manager.task_table
    dead = ticker.current
    assert not manager.tasks and dead.alive()
    real_tick_loop = table.tick_loop
    died_in = []

    def tick_loop(thread):
        if not died_in:
            died_in.append(thread)
            raise SystemExit
        real_tick_loop(thread)

    monkeypatch.setattr(table, "tick_loop", tick_loop)
    tid = manager.add_task([holder(manager, "hold", Ticks=3)], start=True)
    assert manager.wait_task(tid, 10.0).name == "Success"
    assert died_in == [dead] and ticker.restarts == 1 and not dead.alive()
    assert ticker.current is not dead and ticker.alive()
    assert f"The ticker thread {dead.name} died: SystemExit" in caplog.text
    assert f"The ticker thread {dead.name} is dead: starting a new one (restart 1)" in caplog.text
    tid = manager.add_task([holder(manager, "hold", Ticks=2)], start=True)
    assert manager.wait_task(tid, 10.0).name == "Success"


def test_a_blocked_task_is_left_to_its_thread_and_the_others_go_on(manager, tmp_path):
    from skiros2_common.testing import wait_for

    manager.load_skills("skiros2_skill_ros_test_lib")
    manager.add_skill("block")
    mark = tmp_path / "returned"
    blocked = manager.add_task([holder(manager, "block", Seconds=3.0, File=str(mark))], start=True)
    task = manager.tasks[blocked]
    assert wait_for(lambda: task.busy_for() > manager.ticker.deadline, 5.0)
    assert wait_for(lambda: manager.ticker.detached == 1, 5.0)
    assert manager.tasks[blocked].snapshot()[0]["progress_message"].startswith("Blocked: execute of skiros:Block")
    other = manager.add_task([holder(manager, "hold", Ticks=5)], start=True)
    assert manager.wait_task(other, 2.5).name == "Success" and not mark.exists()
    assert manager.wait_task(blocked, 10.0).name == "Success" and mark.exists()


# --- CLI value parsing ---------------------------------------------------------------------------
class _FakeWmi:
    def __init__(self, elements):
        self.elements = {e.id: e for e in elements}

    def get_element(self, eid):
        from skiros2_world_model.core.world_model_abstract_interface import WmException

        if eid not in self.elements:
            raise WmException(f"no element '{eid}'")  # what the world model interfaces raise
        return self.elements[eid]

    def resolve_elements(self, template):
        return [e for e in self.elements.values() if e.label == template.label]


def test_cli_parses_values_by_type():
    from skiros2_common.core.params import Param, ParamTypes
    from skiros2_common.core.world_element import Element
    from skiros2_skill.ros.cli import UsageError, build_params, parse_value
    from skiros2_skill.ros.utils import SkillHolder

    cup = Element("skiros:Product", "cup", "skiros:Product-3")
    wmi = _FakeWmi([cup, Element("skiros:Product", "twin", "skiros:Product-4"),
                    Element("skiros:Product", "twin", "skiros:Product-5")])
    h = SkillHolder("/r", "skiros:Typed", "typed", {
        "F": Param("F", "", 1.0, ParamTypes.Required), "I": Param("I", "", 1, ParamTypes.Optional),
        "B": Param("B", "", False, ParamTypes.Optional), "S": Param("S", "", "", ParamTypes.Optional),
        "D": Param("D", "", dict, ParamTypes.Optional), "L": Param("L", "", list, ParamTypes.Optional),
        "E": Param("E", "", Element("skiros:Product"), ParamTypes.Required)})
    params = build_params(h, ["F=2", "I=-4", "B=On", "S=a=b", 'D={"x": [1]}', "L=[1, 'two']", "E=skiros:Product-3"],
                          lambda: wmi)
    assert [params[k].value for k in "FIBSDL"] == [2.0, -4, True, "a=b", {"x": [1]}, [1, "two"]]
    assert params["E"].value is cup
    assert parse_value(h.ph["E"], "cup", lambda: wmi) is cup
    assert parse_value(h.ph["E"], "skiros:Product-9", lambda: None).id == "skiros:Product-9"  # no world model
    for text, message in [("twin", "several skiros:Product are labelled 'twin'"), ("mug", "no skiros:Product labelled"),
                          ("skiros:Product-9", "no element 'skiros:Product-9'")]:
        with pytest.raises(UsageError, match=message):
            parse_value(h.ph["E"], text, lambda t=text: _FakeWmi([cup]) if "9" in t else wmi)
    for key, text in [("F", "x"), ("I", "1.5"), ("B", "maybe"), ("D", "[1]"), ("L", "{")]:
        with pytest.raises(UsageError, match=f"{key}: '"):
            parse_value(h.ph[key], text, lambda: wmi)
    with pytest.raises(UsageError, match="'Z' is not a parameter of typed"):
        build_params(h, ["Z=1"], lambda: wmi)
