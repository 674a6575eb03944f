"""The world-model interface's contract, run against every implementation: ``wmi`` is the in-process
:class:`~skiros2_world_model.core.local_world_model_interface.LocalWorldModelInterface` and the ROS
``WorldModelInterface`` talking to a real server node (one for the module, its scene emptied before each test).
A test of this folder passes for both or the two have drifted apart.
"""

import pytest

EMPTY_SCENE = """@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
skiros:Scene-0 a owl:NamedIndividual, skiros:Scene ; rdfs:label "contract" ; skiros:FrameId "map" .
"""


@pytest.fixture(scope="module")
def wm_server(ros_node, tmp_path_factory):
    """A world model server node ``/wm`` for the module (no journal), stopped by PID at the end."""
    import rospy

    from skiros2_common.testing import NodeProcess

    workspace = tmp_path_factory.mktemp("contract_ws")
    (workspace / "empty.turtle").write_text(EMPTY_SCENE)
    if rospy.has_param("/wm"):
        rospy.delete_param("/wm")
    log = workspace.parent / f"{workspace.name}.log"
    proc = NodeProcess(["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                        f"_workspace_dir:={workspace}", "_journal:=false"], dict(ros_node.env), str(log)).start()
    try:
        rospy.wait_for_service("/wm/get", timeout=30.0)
    except rospy.ROSException:
        proc.stop()
        pytest.fail(f"the world model server did not start:\n{proc.output()}")
    yield proc
    proc.stop()
    if rospy.has_param("/wm"):
        rospy.delete_param("/wm")


@pytest.fixture(params=["in-process", "server"])
def wmi(request):
    """A world-model interface on an empty scene: in-process, or over ROS to the module's server."""
    if request.param == "in-process":
        from skiros2_world_model.core.local_world_model_interface import LocalWorldModelInterface

        yield LocalWorldModelInterface("contract")
        return
    request.getfixturevalue("wm_server")
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    client = WorldModelInterface("contract")
    assert client.load("empty.turtle")
    yield client
