"""``rosrun skiros2_task plan "<goal>" [--robot R]``: plan a goal and print the plan, executing nothing.

.. code-block:: text

    $ rosrun skiros2_task plan "(skiros:contain skiros:LargeBox-80 skiros:Starter-145)"
    1. drive_fake     /test_robot  StartLocation=skiros:unknown_location-3 TargetLocation=skiros:LargeBox-51
    2. pick_fake      /test_robot  Container=skiros:LargeBox-51 Object=skiros:Starter-145 Arm=... Gripper=...
    ...
    plan: 4 steps (pyperplan, 0.21 s); request files in /home/me/.ros/skiros2_task/requests/20260512-...

It plans in its own process, as the task manager does, from the world model and the skills of the running skill
managers (``--robot R``: only the skills of robot R's manager, so every step is R's); the domain, problem and plan
are saved like the task manager's requests (``--dir``; default the task manager's ``~workspace_dir`` or
``$ROS_HOME/skiros2_task``). The planner and its bounds default to the task manager's parameters (``/tm/planner``,
``/tm/planner_timeout``, ...) when they are set. Exit codes: 0 a plan (or the goal already holds), 1 planning
failed or was interrupted, 2 usage or connection errors.
"""

from __future__ import annotations

import argparse
import json
import sys

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_USAGE = 2


class UsageError(Exception):
    """A usage or connection problem (exit code 2)."""


def make_parser():
    parser = argparse.ArgumentParser(
        prog="plan", description="Plan a goal with the skills of the running skill managers and print the plan "
                                 "(nothing is executed).",
        epilog="Exit codes: 0 a plan or nothing to do, 1 planning failed, 2 usage or connection error.")
    parser.add_argument("goal", help="PDDL goal, e.g. \"(skiros:contain skiros:LargeBox-80 skiros:Starter-145)\"")
    parser.add_argument("--robot", "-r", help="plan with the skills of this robot only: its manager's name "
                                              "(/test_robot) or its world-model id or label")
    parser.add_argument("--planner", help="pyperplan or fast-downward (default: /tm/planner, else pyperplan)")
    parser.add_argument("--timeout", type=float, help="planner timeout in s (default: /tm/planner_timeout, else 30)")
    parser.add_argument("--dir", help="folder of the saved requests (default: /tm/workspace_dir, else "
                                      "$ROS_HOME/skiros2_task)")
    parser.add_argument("--wait", type=float, default=5.0, help="seconds to wait for the skill managers (default 5)")
    parser.add_argument("--json", action="store_true", help="print the task JSON (the AssignTask result) instead")
    return parser


def _tm_param(name, default):
    import rospy

    try:
        return rospy.get_param(f"/tm/{name}", default)
    except Exception:  # noqa: BLE001 - no parameter server answer: the default
        return default


def _robot_element(wmi, manager, robot_arg):
    """The robot element of ``manager`` (by its ``skiros:SkillMgr``), or the element ``robot_arg`` names."""
    from skiros2_common.core.world_element import Element

    robots = wmi.resolve_elements(Element("cora:Robot"))
    for r in robots:
        if r.hasProperty("skiros:SkillMgr", not_none=True) and \
                "/" + str(r.getProperty("skiros:SkillMgr").value).lstrip("/") == manager:
            return r
    for r in robots:
        if robot_arg in (r.id, r.label):
            return r
    return None


def _select(args, sli, wmi):
    """(skills by label, skill elements or None) for the request; raises UsageError."""
    from skiros2_common.core.world_element import Element

    agents = dict(sli.agents)
    if not args.robot:
        skills = {}
        for _name, agent in sorted(agents.items()):
            for label, holder in agent.get_skill_list().items():
                skills.setdefault(label, []).append(holder)
        return skills, None
    agent = sli.get_agent(args.robot)
    robot = None
    if agent is None:  # a robot element's id or label
        robot = next((r for r in wmi.resolve_elements(Element("cora:Robot")) if args.robot in (r.id, r.label)), None)
        if robot is not None:
            agent = sli.get_agent(robot)
    if agent is None:
        raise UsageError(f"no skill manager of robot '{args.robot}' (managers: {', '.join(sorted(agents)) or 'none'})")
    robot = robot or _robot_element(wmi, agent.name, args.robot)
    if robot is None:
        raise UsageError(f"the world model has no robot of the manager {agent.name}")
    elements = [e for e in wmi.resolve_elements(Element("skiros:Skill"))
                if any(r["src"] == robot.id for r in e.getRelations(pred="skiros:hasSkill"))]
    skills = {label: [holder] for label, holder in agent.get_skill_list().items()}
    return skills, elements


def _arg_text(holder):
    parts = []
    for key, param in holder.ph.getParamMap().items():
        if key == "Robot" or not param.values:
            continue
        value = param.values[0]
        parts.append(f"{key}={getattr(value, 'id', value) or getattr(value, 'type', value)}")
    return " ".join(parts)


def print_plan(outcome, folder, out=sys.stdout):
    """Prints the steps of a planned outcome, one line each: number, skill, manager, parameters."""
    children = outcome.tree.children if outcome.tree is not None else []
    width = max((len(c.name) for c in children), default=0)
    for i, holder in enumerate(children, 1):
        print(f"{i:2d}. {holder.name:<{width}}  {holder.manager or '-'}  {_arg_text(holder)}", file=out)


def run(args, sli, wmi):
    import rospkg

    from skiros2_task.core.pipeline import CODE_FAILURE, CODE_NO_SKILLS, PlanningRequest
    from skiros2_task.core.planner import DEFAULT_MEMORY_LIMIT, DEFAULT_PLANNER, DEFAULT_TIMEOUT
    from skiros2_task.core.requests import RequestStore

    if not sli.has_active_agents() and not sli.wait_for_agents(args.wait):
        raise UsageError(f"no skill manager found within {args.wait:g} s; start one (roslaunch skiros2 skiros.launch)")
    skills, elements = _select(args, sli, wmi)
    import os

    root = args.dir or _tm_param("workspace_dir", "") or os.path.join(rospkg.get_ros_home(), "skiros2_task")
    store = RequestStore(root, _tm_param("keep_requests", 100))
    folder = store.new(args.goal, "plan (command line)")
    planner = args.planner or _tm_param("planner", DEFAULT_PLANNER)
    request = PlanningRequest(
        wmi, skills, args.goal, planner=planner, timeout=args.timeout or _tm_param("planner_timeout", DEFAULT_TIMEOUT),
        memory_limit=_tm_param("planner_memory_limit", DEFAULT_MEMORY_LIMIT), directory=folder,
        skill_elements=elements,
        on_phase=lambda text: print(f"[plan] {text}", file=sys.stderr))
    try:
        outcome = request.run()
    except KeyboardInterrupt:
        request.cancel()
        print(f"plan: interrupted; request files in {folder}", file=sys.stderr)
        return EXIT_FAILED
    store.finish(folder, outcome)
    if outcome.code == CODE_FAILURE:
        print(f"plan: {outcome.message}", file=sys.stderr)
        print(f"plan: FAILED ({outcome.reason}); request files in {folder}")
        return EXIT_FAILED
    if outcome.code == CODE_NO_SKILLS:
        print(f"plan: the goal already holds, nothing to do; request files in {folder}")
        return EXIT_OK
    if args.json:
        print(json.dumps(json.loads(store.result_message(outcome, folder)), indent=1))
    else:
        print_plan(outcome, folder)
    print(f"plan: {len(outcome.steps)} steps ({planner}, {outcome.times.get('planning', 0.0):.2f} s); "
          f"request files in {folder}")
    return EXIT_OK


def main(argv=None):
    args = make_parser().parse_args(sys.argv[1:] if argv is None else argv)
    import rosgraph
    import rospy

    try:
        rosgraph.Master("/plan_cli").getPid()
    except Exception:  # noqa: BLE001 - any failure to reach the master
        print(f"plan: no ROS master at {rosgraph.get_master_uri()} (start roscore or roslaunch skiros2 skiros.launch)",
              file=sys.stderr)
        return EXIT_USAGE
    rospy.init_node("plan_cli", anonymous=True, disable_signals=True)
    import skiros2_common.tools.logger as log

    log.set_level("warn")  # stdout is the plan; the interfaces' info lines would mix into it
    from skiros2_skill.ros.skill_layer_interface import SkillLayerInterface
    from skiros2_world_model.ros.world_model_interface import WmException, WorldModelInterface

    sli = None
    try:
        wmi = WorldModelInterface("plan_cli")
        sli = SkillLayerInterface("plan_cli")
        return run(args, sli, wmi)
    except UsageError as exc:
        print(f"plan: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except WmException as exc:
        print(f"plan: the world model does not answer: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return EXIT_FAILED
    finally:
        if sli is not None:
            sli.shutdown()
        rospy.signal_shutdown("done")
