"""The SkiROS2 demo, headless.

Default: use case A of the SkiROS2 paper on the pybullet simulator (skiros2_examples/launch/pick_place_sim.launch):
a mobile Panda is given the goal "the red cube in tray_b"; the task manager plans drive, pick, drive, place from
the world model, the skill manager runs the plan on the simulated robot, and the demo runner checks the result in
the simulation and in the world model. The last line is the runner's "RESULT: success ..." or
"RESULT: failure ..."; the exit code is the runner's (0 success, 1 failure, 2 the system did not come up).

--quick: the quick tour without a simulator: a world model and a skill manager, a scene, a skill with an inferred
parameter, then task planning with the planning example's fake skills (skiros2_examples) and the task_plan skill.

Started by demo.sh (which sets up the workspace first). Everything runs on a private roscore on a free
port and is stopped at the end; pass --keep to leave it running until Ctrl-C.
"""

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time

from skiros2_common.core.vocabulary import SCENE_ROOT
from skiros2_common.testing import NodeProcess, RosMaster

LIBRARIES = ["skiros2_examples", "skiros2_std_skills"]
SKILLS = ["wait", "wm_move_object", "wm_set_relation", "task_plan", "drive_fake", "pick_fake", "place_fake"]


def step(text):
    print(f"\n=== {text}", flush=True)


def wait_until(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.1)
    raise RuntimeError(f"timed out after {timeout:.0f} s waiting for {what}")


def run(cmd, env):
    """Runs a command, showing its output; returns its exit code."""
    print("$ " + " ".join(cmd), flush=True)
    return subprocess.run(cmd, env=env).returncode


def demo(master, logs, started):
    import rospy
    import tf2_ros

    from skiros2_common.core.world_element import Element
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    env = master.env
    step("Starting the world model (node /wm, with the spatial reasoner), the skill manager of robot test_robot "
         "(standard skills and the planning example's drive/pick/place) and the task manager /tm")
    system = NodeProcess(["roslaunch", "--wait", "skiros2", "skiros.launch", "robot_name:=test_robot",
                          f"libraries_list:=[{', '.join(LIBRARIES)}]", f"skill_list:=[{', '.join(SKILLS)}]"],
                         env, os.path.join(logs, "skiros.launch.log")).start()
    started.append(system)
    os.environ.update(env)
    rospy.init_node("skiros2_demo", anonymous=True, disable_signals=True)
    tf_buffer = tf2_ros.Buffer()
    tf2_ros.TransformListener(tf_buffer)
    wmi = WorldModelInterface("demo", make_cache=True, wait_timeout=30.0)
    wait_until(lambda: wmi.resolve_element(Element("cora:Robot", "skiros:test_robot")) is not None, 60,
               "the skill manager to register robot test_robot")
    print(f"world model and skill manager up (logs: {system.log_path})")

    step("The scene: the robot with its arm, gripper and camera, instanciated from the ontology's templates")
    run(["rosrun", "skiros2_world_model", "view_scene"], env)

    step("Adding two boxes and a product (a cube) in the first box")
    scene = wmi.get_element(SCENE_ROOT)
    boxes = []
    for i, label in enumerate(("box_a", "box_b")):
        box = Element("skiros:LargeBox", label)
        box.setData(":Position", [0.5, -0.3 + 0.6 * i, 0.0])
        box.setData(":Orientation", [0.0, 0.0, 0.0, 1.0])
        box.addRelation(scene.id, "skiros:contain", "-1")
        boxes.append(wmi.add_element(box))
    cube = Element("skiros:Product", "cube")
    cube.setData(":Position", [0.0, 0.0, 0.1])
    cube.setData(":Orientation", [0.0, 0.0, 0.0, 1.0])
    cube.setProperty("skiros:Weight", 0.2)
    cube.addRelation(boxes[0].id, "skiros:contain", "-1")
    cube = wmi.add_element(cube)
    print(f"added {boxes[0].id}, {boxes[1].id} and {cube.id}")
    run(["rosrun", "skiros2_world_model", "view_scene"], env)

    step("Every element with a pose is a tf frame: the cube in the map frame")
    wait_until(lambda: tf_buffer.can_transform("map", cube.id, rospy.Time(0)), 10, f"the tf frame {cube.id}")
    t = tf_buffer.lookup_transform("map", cube.id, rospy.Time(0)).transform.translation
    print(f"map -> {cube.id}: x={t.x:.2f} y={t.y:.2f} z={t.z:.2f}")

    step(f"Running skill wm_move_object: Object={cube.id}, TargetLocation={boxes[1].id}; "
         "StartLocation is inferred from the world model")
    code = run(["rosrun", "skiros2_skill", "skill", "run", "wm_move_object", f"Object={cube.id}",
                f"TargetLocation={boxes[1].id}", "--manager", "test_robot", "--timeout", "30"], env)
    if code != 0:
        raise RuntimeError(f"the skill failed (exit code {code})")

    step("Where is the cube now? (SPARQL over the world model)")
    run(["rosrun", "skiros2_world_model", "simple_query",
         f"SELECT ?container WHERE {{ ?container skiros:contain {cube.id} . }}"], env)
    wait_until(lambda: tf_buffer.can_transform(boxes[1].id, cube.id, rospy.Time(0)), 10, "the moved frame")
    print(f"{cube.id} is now published in the frame of {boxes[1].id}")

    plan_and_run(env, wmi, f"(skiros:contain {boxes[0].id} {cube.id})", cube)


def describe(holder):
    """One plan step as text: the skill and its parameters that name world-model elements."""
    from skiros2_examples.sim_demo.runner import describe_step

    return describe_step(holder)


def plan_and_run(env, wmi, goal, cube):
    """Task planning: ask the task manager for a plan of ``goal``, then let the task_plan skill plan and run it."""
    from skiros2_common.core.world_element import Element
    from skiros2_skill.ros.utils import deserialize_skill
    from skiros2_task.ros.task_manager_interface import TaskManagerInterface

    robot = wmi.get_element(wmi.resolve_element(Element("cora:Robot", "skiros:test_robot")).id)
    at = [r["dst"] for r in robot.getRelations("-1", "skiros:at")]
    step(f"Task planning, goal {goal}: the robot is at {', '.join(at) or 'nowhere'}; "
         "the planning skills drive_fake, pick_fake and place_fake describe their effects")
    tm = TaskManagerInterface(author="demo", wait=30.0)
    if not tm.plan(goal, wait=30.0):
        raise RuntimeError("the task manager /tm/task_plan does not answer")
    result = tm.wait_for_result(60.0)
    if result is None or result.progress_code != 3:
        raise RuntimeError(f"no plan: {result.progress_message if result else 'no answer within 60 s'}")
    plan = deserialize_skill(result.progress_message)
    print("the task manager's plan (PDDL from the world model, solved by the planner):")
    for i, holder in enumerate(plan.children, 1):
        print(f"  {i}. {describe(holder)}")

    step("Running skill task_plan with that goal: it plans again and executes the plan as its children")
    code = run(["rosrun", "skiros2_skill", "skill", "run", "task_plan", f"Goal={goal}", "--manager", "test_robot",
                "--timeout", "60"], env)
    if code != 0:
        raise RuntimeError(f"task_plan failed (exit code {code})")

    step("The world model after the plan (SPARQL): where is the cube, where is the robot?")
    run(["rosrun", "skiros2_world_model", "simple_query",
         f"SELECT ?container WHERE {{ ?container skiros:contain {cube.id} . }}"], env)
    run(["rosrun", "skiros2_world_model", "simple_query",
         f"SELECT ?location WHERE {{ {robot.id} skiros:at ?location . }}"], env)


def simulation_demo(master, logs, started, args):
    """Use case A (or B) on the simulator; returns the demo runner's exit code."""
    env = master.env
    launch = ["roslaunch", "--wait", "skiros2_examples", "pick_place_sim.launch", "runner:=false",
              f"gui:={str(args.gui).lower()}", f"obstacle:={str(args.obstacle).lower()}"]
    step("Starting the simulator (pybullet, headless{}), the world model, the skill manager of mobile_panda "
         "with the simulator's skills, the task manager and the stop guard".format(" + window" if args.gui else ""))
    system = NodeProcess(launch, env, os.path.join(logs, "pick_place_sim.launch.log")).start()
    started.append(system)
    print(f"logs: {system.log_path}", flush=True)
    step(f"The demo runner: goal {args.goal}, mode {args.mode}")
    runner = subprocess.Popen(["rosrun", "skiros2_examples", "pick_place_runner", f"_goal:={args.goal}",
                               f"_mode:={args.mode}"], env=env)
    while runner.poll() is None:
        if not system.alive():
            runner.terminate()
            runner.wait(10)
            tail = "\n".join(system.output().splitlines()[-15:])
            print(f"{tail}\nRESULT: failure: the simulation system exited (log: {system.log_path})", flush=True)
            return 1
        time.sleep(0.2)
    return runner.returncode


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="the quick tour without a simulator (fake skills)")
    parser.add_argument("--keep", action="store_true", help="leave everything running until Ctrl-C")
    parser.add_argument("--gui", action="store_true", help="simulator: RViz and the pybullet window (needs a display)")
    parser.add_argument("--goal", default="(skiros:contain tray_b cube_red)",
                        help="simulator: the goal (element labels may stand for ids; default: %(default)s)")
    parser.add_argument("--mode", choices=("plan", "recover", "stop"), default="plan",
                        help="simulator: plan (use case A), recover or stop (use case B; see pick_place_sim.launch)")
    parser.add_argument("--obstacle", action="store_true", help="simulator: a board in the way of placing (use case B)")
    args = parser.parse_args()
    # SIGTERM (kill, timeout) stops the demo like Ctrl-C: everything it started is stopped.
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    logs = tempfile.mkdtemp(prefix="skiros2_demo_")
    master = RosMaster(os.path.join(logs, "ros_home")).start()
    started = []
    try:
        if args.quick:
            demo(master, logs, started)
            step("Demo done")
            code = 0
        else:
            code = simulation_demo(master, logs, started, args)
        if args.keep:
            print(f"Everything keeps running on ROS_MASTER_URI={master.uri}; Ctrl-C to stop.")
            while True:
                time.sleep(1)
        return code
    except RuntimeError as e:
        print(f"\nLogs are in {logs}\nRESULT: failure: {e}", flush=True)
        return 1
    except KeyboardInterrupt:
        return 0
    finally:
        for proc in started:
            proc.stop()
        master.stop()


if __name__ == "__main__":
    sys.exit(main())
