"""The blackboard rules (reference §3.8): reading, keep_default, merging, unset, remaps, specify, shared lists,
and one blackboard per task."""

import pytest
from skiros2_skill_test_lib.primitives import consume, observe, pop_queue

from skiros2_common.core.abstract_skill import State
from skiros2_common.core.params import Param, ParamHandler, ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_skill.core import blackboard as bbm
from skiros2_skill.core.skill import ParallelFf


@pytest.fixture(autouse=True)
def _clear():
    del consume.seen[:]
    del pop_queue.popped[:]


def ph(**params):
    h = ParamHandler()
    for k, (value, kind) in params.items():
        h.addParam(k, value, kind)
    return h


# --- the rules on ParamHandlers -----------------------------------------------------------------
def test_read_keep_default_rule():
    node = ph(Typed=(int, ParamTypes.Optional), WithDefault=(2, ParamTypes.Optional),
              Abstract=(Element("skiros:Product"), ParamTypes.Inferred),
              Pinned=(Element("skiros:Product", "", "skiros:Product-3"), ParamTypes.Required))
    board = ph(Typed=(5, 1), WithDefault=(9, 1), Abstract=(Element("skiros:Product", "", "skiros:Product-7"), 1),
               Pinned=(Element("skiros:Product", "", "skiros:Product-8"), 1), Other=(1, 1))
    bbm.read(node, board)
    assert node["Typed"].value == 5  # type only: overwritten
    assert node["WithDefault"].value == 2  # a default value: kept
    assert node["Abstract"].value.id == "skiros:Product-7"  # abstract default: overwritten
    assert node["Pinned"].value.id == "skiros:Product-3"  # concrete default, other element: kept
    assert "Other" not in node
    bbm.read(node, board, keep_default=False)
    assert node["WithDefault"].value == 9


def test_read_same_element_default_is_overwritten():
    node = ph(Pinned=(Element("skiros:Product", "", "skiros:Product-3"), ParamTypes.Required))
    fresh = Element("skiros:Product", "new label", "skiros:Product-3")
    bbm.read(node, ph(Pinned=(fresh, 1)))
    assert node["Pinned"].value is fresh


def test_merge_rules():
    board = ph(Kept=(1, 1), Gone=(2, 1))
    node = ph(Kept=(int, 1), Gone=(int, 1), New=(3, 1), Empty=(str, 1))
    node["Kept"].value = 10
    bbm.merge(board, node)
    assert board["Kept"].value == 10
    assert "Gone" not in board  # unspecified in the node: removed (the unset rule)
    assert board["New"].value == 3
    assert "Empty" not in board  # not added while it has no value


def test_merge_shares_value_lists():
    board = ParamHandler()
    node = ph(Queue=(dict, 1))
    node["Queue"].addValue({"a": 1})
    bbm.merge(board, node)
    other = ph(Queue=(dict, 1))
    bbm.read(other, board)
    other["Queue"].values.pop(0)  # in place: every holder sees it
    assert node["Queue"].values == [] and board["Queue"].values == []


def test_merge_type_change_replaces_the_entry():
    board = ph(X=(1, 1))
    node = ph(X=("text", 1))
    bbm.merge(board, node)
    assert board["X"].value == "text"
    assert isinstance(board["X"], Param)


def test_read_ignores_incompatible_types():
    node = ph(X=(int, 1))
    bbm.read(node, ph(X=("text", 1)))
    assert not node["X"].isSpecified()


# --- the rules in running tasks -----------------------------------------------------------------
def test_output_flows_to_the_next_skill(build):
    task = build.task(build.skill("Produce", "produce", Value=4, remap={"Out": "In"}),
                      build.skill("Consume", "consume", Label="reader"))
    assert task.run() is State.Success
    assert consume.seen == [("reader", 4, 2)]
    assert task.blackboard["In"].value == 4


def test_keep_default_protects_a_default_value(build):
    task = build.task(build.skill("Produce", "produce", Value=4, remap={"Out": "N"}),
                      build.skill("Produce", "produce", Value=6, remap={"Out": "In"}),
                      build.skill("Consume", "consume", Label="reader"))
    assert task.run() is State.Success
    assert consume.seen == [("reader", 6, 2)]  # N keeps its default 2 (issue #49), In takes the blackboard's


def test_required_param_missing_fails_naming_it(build):
    task = build.task(build.skill("Consume", "consume", Label="reader"))
    assert task.run() is State.Failure
    node = task.root.children[0]
    assert node.progress_code == -1
    assert "Missing required parameter(s): In" in node.progress_msg
    assert consume.seen == []


def test_unset_removes_the_key_at_the_next_merge(build):
    task = build.task(build.skill("Produce", "produce", Value=4), build.skill("Unset", "unset"))
    assert task.run() is State.Success
    assert "Out" not in task.blackboard
    task = build.task(build.skill("Produce", "produce", Value=4), build.skill("Unset", "unset"),
                      build.skill("Consume", "consume"))
    assert task.run() is State.Failure  # the consumer finds no In any more
    assert "Missing required parameter(s): In" in task.message


def test_remap_and_specify_in_a_compound(build):
    task = build.task(build.skill("ProduceConsume", "produce_consume"))
    assert task.run() is State.Success
    assert consume.seen == [("inner", 7, 2)]
    assert task.blackboard["Result"].value == 7
    assert "Out" not in task.blackboard and "In" not in task.blackboard
    assert task.root.children[0].params["Result"].value == 7  # the compound reads it after its children


def test_remaps_propagate_to_descendants_and_chains_collapse(build):
    task = build.task(build.skill("RemapChain", "remap_chain"))
    assert task.run() is State.Success
    assert consume.seen == [("chain", 5, 2)]
    assert task.blackboard["Final"].value == 5
    assert "Mid" not in task.blackboard and "Out" not in task.blackboard
    compound = task.root.children[0]
    produce = compound.children[0].children[0]
    assert produce.remaps == {"Out": "Final", "Mid": "Final"}
    assert "Final" in produce.params and "Out" not in produce.params


def test_remap_on_a_wrapper_applies_to_children_added_later(build):
    node = build.skill("ProduceConsume", "produce_consume", remap={"Result": "Answer"})
    task = build.task(node)
    assert task.run() is State.Success
    assert task.blackboard["Answer"].value == 7
    assert "Result" not in task.blackboard


def test_remap_onto_an_existing_key_is_refused(build, caplog):
    node = build.skill("Consume", "consume")
    node.remap("In", "N")
    assert "In" in node.params and node.params["N"].value == 2
    assert "cannot remap 'In' onto the existing parameter 'N'" in caplog.text


def test_shared_lists_between_parallel_producer_and_consumer(build):
    task = build.task(build.node(ParallelFf(), build.skill("PushQueue", "push_queue", Count=3),
                                 build.skill("PopQueue", "pop_queue", Expect=3)))
    assert task.run(20) is State.Success
    assert pop_queue.popped == [{"n": 0}, {"n": 1}, {"n": 2}]  # each consumed once


def test_each_task_has_its_own_blackboard(build):
    t1 = build.task(build.skill("Produce", "produce", Value=1, remap={"Out": "In"}), build.scripted("a", 3),
                    build.skill("Consume", "consume", Label="t1"))
    t2 = build.task(build.skill("Produce", "produce", Value=2, remap={"Out": "In"}), build.scripted("b", 2),
                    build.skill("Consume", "consume", Label="t2"))
    for _ in range(5):
        t1.tick()
        t2.tick()
    assert t1.state is State.Success and t2.state is State.Success
    assert sorted(consume.seen) == [("t1", 1, 2), ("t2", 2, 2)]
    assert t1.blackboard is not t2.blackboard
    assert t1.blackboard["In"].value == 1 and t2.blackboard["In"].value == 2


def test_task_blackboard_can_be_seeded(build):
    seed = ParamHandler()
    seed.addParam("In", 42, ParamTypes.Optional)
    task = build.task(build.skill("Consume", "consume", Label="seeded"), blackboard=seed)
    assert task.run() is State.Success
    assert consume.seen == [("seeded", 42, 2)]


def test_element_values_follow_the_world_model(build, wmi):
    del observe.seen[:]
    task = build.task(build.skill("MakeElement", "make_element"), build.skill("Observe", "observe",
                                                                              remap={"Item": "Out"}))
    assert task.tick() is State.Running
    made = task.blackboard["Out"].value
    assert made.id.startswith("skiros:Product-")
    assert observe.seen[-1].id == made.id
    wmi.set_property(made.id, "skiros:Weight", 2.5)
    task.tick()
    assert observe.seen[-1].getProperty("skiros:Weight").value == 2.5  # synced from the world model
    wmi.remove_element(made)
    task.tick()
    assert observe.seen[-1] is None  # a deleted element is dropped
    assert "Out" not in task.blackboard  # and the key goes at the next merge
