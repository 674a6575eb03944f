"""The pybullet_sim node (pybullet_sim.launch: with robot_state_publisher) on a real roscore, stepping as fast as
it can (real_time_factor 0): each action succeeds
and fails as it should, a grasped cube stays in the hand through a drive, cancel stops the robot, the services
work, and joint states come at 100 Hz of simulated time (with /use_sim_time, on a master of its own).
"""

import math
import statistics
import subprocess

import pytest

NODE = "/sim"
NS = "/mobile_panda"
DOWN = (1.0, 0.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def sim_node(ros_node, tmp_path_factory):
    from skiros2_common.testing import NodeProcess, clear_private_params

    log = tmp_path_factory.mktemp("sim") / "sim.log"
    proc = NodeProcess(["roslaunch", "skiros2_examples", "pybullet_sim.launch", "real_time_factor:=0"],
                       dict(ros_node.env), str(log)).start()
    try:
        proc.wait_for_services([f"{NODE}/reset", f"{NODE}/set_object_pose", f"{NS}/arm/zero_wrench"], timeout=60)
        clients = Clients()
        yield proc, clients
    finally:
        proc.stop()
        clear_private_params(NODE)
        clear_private_params(NS)


class Clients:
    """Action clients and service proxies of the simulated robot."""

    def __init__(self):
        import actionlib
        import rospy
        import tf2_ros
        from move_base_msgs.msg import MoveBaseAction
        from std_srvs.srv import Trigger

        from skiros2_examples.msg import GripperAction, MoveArmAction, MoveJointsAction
        from skiros2_examples.srv import SetObjectPose

        self.base = actionlib.SimpleActionClient(f"{NS}/move_base", MoveBaseAction)
        self.arm = actionlib.SimpleActionClient(f"{NS}/arm/move_to", MoveArmAction)
        self.joints = actionlib.SimpleActionClient(f"{NS}/arm/move_joints", MoveJointsAction)
        self.gripper = actionlib.SimpleActionClient(f"{NS}/gripper/command", GripperAction)
        for client in (self.base, self.arm, self.joints, self.gripper):
            assert client.wait_for_server(rospy.Duration(20)), "action servers not up"
        self.reset = rospy.ServiceProxy(f"{NODE}/reset", Trigger)
        self.set_pose = rospy.ServiceProxy(f"{NODE}/set_object_pose", SetObjectPose)
        self.zero = rospy.ServiceProxy(f"{NS}/arm/zero_wrench", Trigger)
        self.tf = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(self.tf)

    def send(self, client, goal, timeout=60.0):
        """(state, status text, result) of a goal sent and waited for."""
        import rospy

        from skiros2_common.ros.actions import send_goal

        send_goal(client, goal)  # a goal refused at once: its result may come before actionlib stores the handle
        assert client.wait_for_result(rospy.Duration(timeout)), f"no result within {timeout} s"
        return client.get_state(), client.get_goal_status_text(), client.get_result()

    def where(self, frame, parent="map"):
        import rospy

        t = self.tf.lookup_transform(parent, frame, rospy.Time(0), rospy.Duration(5.0)).transform.translation
        return t.x, t.y, t.z


def pose_stamped(frame, x, y, z, q=(0.0, 0.0, 0.0, 1.0)):
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, z
    msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z, msg.pose.orientation.w = q
    return msg


def yaw_q(yaw):
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


@pytest.fixture
def robot(sim_node):
    _, clients = sim_node
    assert clients.reset().success
    return clients


SUCCEEDED, PREEMPTED, ABORTED = 3, 2, 4


def test_pick_drive_and_place_through_the_actions(robot):
    from move_base_msgs.msg import MoveBaseGoal

    from skiros2_examples.msg import GripperGoal, MoveArmGoal, MoveJointsGoal

    state, text, _ = robot.send(robot.base, MoveBaseGoal(target_pose=pose_stamped("map", -0.3, 0.45, 0, yaw_q(1.5708))))
    assert state == SUCCEEDED, text
    assert robot.send(robot.gripper, GripperGoal(width=0.08))[0] == SUCCEEDED
    state, text, res = robot.send(robot.arm, MoveArmGoal(target=pose_stamped("cube_red", 0, 0, 0.1, DOWN), speed=0.25))
    assert state == SUCCEEDED and res.success and res.position_error < 0.005, text
    state, text, res = robot.send(robot.arm, MoveArmGoal(target=pose_stamped("cube_red", 0, 0, 0, DOWN), speed=0.05))
    assert state == SUCCEEDED and res.position_error < 0.005, text
    state, text, res = robot.send(robot.gripper, GripperGoal(width=0.0, max_effort=40.0))
    assert state == SUCCEEDED and res.held_object == "cube_red" and res.stalled and 0.045 < res.width < 0.052, text
    lift = MoveArmGoal(target=pose_stamped(f"{NS[1:]}/panda_grasptarget", 0, 0, -0.15), speed=0.1)  # tool z is down
    state, text, res = robot.send(robot.arm, lift)
    assert state == SUCCEEDED, text
    assert res.final_pose.pose.position.z > 0.75
    state, text, res = robot.send(robot.joints, MoveJointsGoal(named_configuration="carry"))
    assert state == SUCCEEDED and len(res.positions) == 7, text
    import rospy

    rospy.sleep(0.3)  # at rest: the objects' tf (30 Hz) and the robot's (100 Hz) describe the same moment
    held_in_hand = robot.where("cube_red", f"{NS[1:]}/panda_grasptarget")
    state, text, _ = robot.send(robot.base, MoveBaseGoal(target_pose=pose_stamped("map", -0.3, -0.45, 0, yaw_q(-1.5708))))
    assert state == SUCCEEDED, text
    rospy.sleep(0.3)
    after_drive = robot.where("cube_red", f"{NS[1:]}/panda_grasptarget")
    assert math.dist(held_in_hand, after_drive) < 0.005
    assert robot.where("cube_red")[1] < -0.5
    tray = robot.where("tray_b")
    state, text, _ = robot.send(robot.arm, MoveArmGoal(target=pose_stamped("tray_b", 0, 0, 0.05, DOWN), speed=0.2))
    assert state == SUCCEEDED, text
    state, text, res = robot.send(robot.gripper, GripperGoal(width=0.08))
    assert state == SUCCEEDED and res.held_object == "" and not res.stalled, text
    rospy.sleep(1.0)
    cube = robot.where("cube_red")
    assert math.dist(cube[:2], tray[:2]) < 0.03 and cube[2] < tray[2] + 0.05


@pytest.mark.parametrize("goal_kind, fields, words", [
    ("arm", {"target": ("nowhere", 0, 0, 0)}, "unknown frame 'nowhere'"),
    ("arm", {"target": ("map", math.nan, 0, 0.5)}, "not finite"),
    ("arm", {"target": ("map", 3.0, 0, 0.5)}, "unreachable pose"),
    ("base", {"target_pose": ("map", 0, 0, 0, (0, 0, 0, 0))}, "no direction"),
    ("joints", {"named_configuration": "dance"}, "unknown configuration 'dance'"),
    ("joints", {"positions": [0.0] * 6}, "expected 7"),
    ("joints", {"positions": [0, 0, 0, 1.0, 0, 1.0, 0]}, "outside its limits"),
    ("gripper", {"width": 0.2}, "outside [0, 0.08]"),
])
def test_bad_goals_abort_with_a_message_and_the_node_goes_on(robot, goal_kind, fields, words):
    from move_base_msgs.msg import MoveBaseGoal

    from skiros2_examples.msg import GripperGoal, MoveArmGoal, MoveJointsGoal

    values = {k: pose_stamped(*v[:4], *(v[4:] or [DOWN])) if isinstance(v, tuple) else v for k, v in fields.items()}
    client, goal = {"arm": (robot.arm, MoveArmGoal), "base": (robot.base, MoveBaseGoal),
                    "joints": (robot.joints, MoveJointsGoal), "gripper": (robot.gripper, GripperGoal)}[goal_kind]
    state, text, _ = robot.send(client, goal(**values))
    assert state == ABORTED and words in text, text
    assert robot.send(robot.joints, MoveJointsGoal(named_configuration="ready"))[0] == SUCCEEDED


def test_cancel_stops_the_base_where_it_is(robot):
    import rospy
    from move_base_msgs.msg import MoveBaseGoal

    from skiros2_common.ros.actions import send_goal

    feedback = []
    send_goal(robot.base, MoveBaseGoal(target_pose=pose_stamped("map", 3.0, 0.0, 0.0)),
              feedback_cb=lambda fb: feedback.append(fb.base_position.pose.position.x))
    from skiros2_common.testing import wait_for

    assert wait_for(lambda: feedback and feedback[-1] > 0.3, 20), "the base does not move"
    robot.base.cancel_goal()
    assert robot.base.wait_for_result(rospy.Duration(10)) and robot.base.get_state() == PREEMPTED
    rospy.sleep(0.3)
    x = robot.where(f"{NS[1:]}/base_link")[0]
    rospy.sleep(0.5)
    assert 0.3 < x < 2.5 and abs(robot.where(f"{NS[1:]}/base_link")[0] - x) < 0.02


def test_set_object_pose_reset_and_zero_wrench(robot):
    import rospy

    res = robot.set_pose("cube_red", pose_stamped("map", 0.5, 0.0, 0.3))
    assert res.success, res.message
    rospy.sleep(1.0)
    x, y, z = robot.where("cube_red")
    assert math.dist((x, y), (0.5, 0.0)) < 0.01 and z < 0.05
    bad = robot.set_pose("teapot", pose_stamped("map", 0, 0, 0))
    assert not bad.success and "no object or obstacle 'teapot'" in bad.message
    bad = robot.set_pose("cube_red", pose_stamped("tray_a", 0, 0, 0))
    assert not bad.success and "must be in map" in bad.message
    assert robot.reset().success
    rospy.sleep(0.5)
    assert robot.where("cube_red")[1] > 1.0
    assert robot.zero().success
    assert "mobile_panda/panda_link0" in rospy.get_param(f"{NS}/robot_description")


def test_joint_states_come_at_100_hz_of_simulated_time_and_clock_is_published(tmp_path):
    from skiros2_common.testing import NodeProcess, RosMaster

    master = RosMaster(str(tmp_path / "ros_home")).start()
    env = dict(master.env)
    proc = None
    try:
        subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=env, check=True, timeout=30)
        proc = NodeProcess(["rosrun", "skiros2_examples", "pybullet_sim", "__name:=sim"], env,
                           str(tmp_path / "sim.log")).start()
        echo = subprocess.run(["rostopic", "echo", "-n", "400", "--noarr", f"{NS}/joint_states/header/stamp"],
                              env=env, capture_output=True, text=True, timeout=120)
        assert echo.returncode == 0, echo.stderr + proc.output()[-3000:]
        secs = [int(line.split()[1]) for line in echo.stdout.splitlines() if line.startswith("secs:")]
        nsecs = [int(line.split()[1]) for line in echo.stdout.splitlines() if line.startswith("nsecs:")]
        stamps = [s + n * 1e-9 for s, n in zip(secs, nsecs, strict=True)]
        assert len(stamps) == 400
        assert all(b > a for a, b in zip(stamps, stamps[1:], strict=False)), "stamps must increase"
        # one message every 0.01 s of simulated time: judged by the typical interval, since a loaded machine may
        # drop a message on the subscriber's side (seen: 97 per simulated second counted in a fresh Debian)
        intervals = [b - a for a, b in zip(stamps, stamps[1:], strict=False)]
        typical = statistics.median(intervals)
        assert typical <= 0.0105, f"joint states every {typical * 1000:.1f} ms of simulated time"
        assert sum(1 for i in intervals if i > 0.015) < len(intervals) // 10, sorted(intervals)[-10:]
        clock = subprocess.run(["rostopic", "echo", "-n", "1", "/clock"], env=env, capture_output=True, text=True,
                               timeout=60)
        assert clock.returncode == 0 and "secs" in clock.stdout
    finally:
        if proc is not None:
            proc.stop()
        master.stop()
