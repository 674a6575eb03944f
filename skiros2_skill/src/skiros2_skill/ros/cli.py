"""``rosrun skiros2_skill skill``: list, run and stop skills of the skill managers from a terminal.

.. code-block:: text

    skill list [--manager NAME]                         the skills of each manager, with their parameters
    skill run SKILL [Key=value ...] [--manager NAME] [--timeout S] [--link-timeout S]
                                                        start SKILL, print its progress until it ends
    skill stop [ID] [--manager NAME]                    preempt task ID (default: every task)

Values are parsed by the parameter's type: numbers, ``true``/``false``, JSON for dict and list parameters, and
world-model elements by id (``Object=skiros:Product-3``) or by label when only one element of the parameter's
type has it. Exit codes: 0 the skill succeeded (or the command worked), 1 the skill failed, was preempted or timed
out, 2 usage or connection errors.

While a task runs, ``run`` tells apart a manager that stopped (no longer registered, or its node refuses
connections: exit 2 at once), one that does not answer (the network to its host is down: ``run`` says so and
waits up to ``--link-timeout`` seconds for it to come back, then follows the task to its end, or exits 2 saying
the task may still run there) and one that answers but reports nothing for 10 s (blocked, or the task's end was
missed: exit 2).
"""

from __future__ import annotations

import argparse
import ast
import json
import queue
import sys
import time

from skiros2_common.core.vocabulary import Progress
from skiros2_skill.core.param_checks import non_finite

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_USAGE = 2
SILENCE = 10.0  # s without progress of a started task, while its manager answers, before `run` gives up on it
PROBE_AFTER = 2.0  # s without progress before `run` asks whether the manager's node still answers
LINK_TIMEOUT = 30.0  # s `run` waits for a manager that stopped answering (network down) before it gives up

_STATE_NAMES = {1: "Success", 2: "Failure", 3: "Running", 4: "Idle"}


class UsageError(Exception):
    """A usage or connection problem (exit code 2)."""


def _manager_names(master):
    """Names of the nodes that serve ``<name>/get_skills`` and ``<name>/command``."""
    _, _, services = master.getSystemState()
    names = {s for s, _ in services}
    return sorted(s[: -len("/get_skills")] for s in names
                  if s.endswith("/get_skills") and s[: -len("/get_skills")] + "/command" in names)


def _connect(args, master):
    """The SkillManagerInterfaces the command is about."""
    from .skill_manager_interface import SkillManagerError, SkillManagerInterface, normalise_manager_name

    if args.manager:
        names = [normalise_manager_name(args.manager)]
    else:
        names = _manager_names(master)
        if not names:
            raise UsageError("No skill manager is running (no <name>/get_skills service). Start one, e.g. "
                             "`roslaunch skiros2 skiros.launch`.")
    out = []
    for name in names:
        try:
            out.append(SkillManagerInterface(name, "skill_cli", timeout=args.wait))
        except SkillManagerError as exc:
            raise UsageError(str(exc)) from None
    return out


# --- values --------------------------------------------------------------------------------------
_TRUE = {"true", "1", "yes", "on", "t", "y"}
_FALSE = {"false", "0", "no", "off", "f", "n"}


def _wmi():
    from skiros2_world_model.ros.world_model_interface import WmException, WorldModelInterface

    try:
        return WorldModelInterface("skill_cli", wait_timeout=2.0)
    except WmException:  # the world model is optional here: ids are then sent as given
        return None


def parse_value(param, text, wmi_factory=_wmi):
    """The value of ``param`` (a Param) for the command-line text ``text``.

    Raises:
        UsageError: the text is not a value of the parameter's type.
    """
    from skiros2_common.core.world_element import Element
    from skiros2_world_model.core.world_model_abstract_interface import WmException

    dtype = param.dataType()
    key = param.key
    if dtype is Element:
        template = param.default if param.hasSpecifiedDefault() else None
        etype = template.type if template is not None else "sumo:Object"
        wmi = wmi_factory()
        if "-" in text.split(":")[-1] and text.split("-")[-1].isdigit():
            if wmi is not None:
                try:
                    return wmi.get_element(text)
                except WmException:
                    raise UsageError(f"{key}: no element '{text}' in the world model") from None
            return Element(etype, "", text)
        if wmi is None:
            raise UsageError(f"{key}: '{text}' is not an element id (like skiros:Product-3), and the world model is "
                             "not reachable to find it by label")
        found = [e for e in wmi.resolve_elements(Element(etype, text)) if e.id]
        if len(found) == 1:
            return found[0]
        if not found:
            raise UsageError(f"{key}: no {etype} labelled '{text}' in the world model (give its id, see "
                             "`rosrun skiros2_world_model view_scene`)")
        raise UsageError(f"{key}: several {etype} are labelled '{text}' ({', '.join(e.id for e in found)}): "
                         "give the id")
    try:
        value = _parse_plain(dtype, text)
    except (ValueError, SyntaxError, TypeError) as exc:
        raise UsageError(f"{key}: '{text}' is not a {dtype.__name__} ({exc})") from None
    bad = non_finite(value)
    if bad:
        raise UsageError(f"{key}: '{text}' is {bad}; numbers must be finite (NaN and infinity are refused)")
    return value


def _parse_plain(dtype, text):
    """A value of a non-Element type from its text."""
    if dtype is bool:
        low = text.strip().lower()
        if low in _TRUE:
            return True
        if low in _FALSE:
            return False
        raise ValueError("not a boolean (true/false)")
    if dtype is int:
        return int(text)
    if dtype is float:
        return float(text)
    if dtype in (dict, list):
        try:
            value = json.loads(text)
        except ValueError:
            value = ast.literal_eval(text)
        if not isinstance(value, dtype):
            raise ValueError(f"not a {dtype.__name__}")
        return value
    if dtype is str:
        return text
    return dtype(text)


def build_params(holder, assignments, wmi_factory=_wmi):
    """``{key: Param}`` for the ``Key=value`` assignments of the command line, checked against the skill."""
    from skiros2_common.core.params import Param

    params = {}
    for item in assignments:
        if "=" not in item:
            raise UsageError(f"'{item}' is not Key=value")
        key, text = item.split("=", 1)
        key = key.strip()
        mine = holder.ph.get(key)
        if mine is None:
            raise UsageError(f"'{key}' is not a parameter of {holder.name} (parameters: {', '.join(holder.ph.keys())})")
        value = parse_value(mine, text, wmi_factory)
        params[key] = Param(key, mine.description, [value], mine.paramType)
    return params


# --- list ----------------------------------------------------------------------------------------
def _describe_param(p):
    from skiros2_common.core.world_element import Element
    from skiros2_common.ros.utils import type2str

    kind = p.paramType.name
    dtype = p.dataType()
    if dtype is Element:
        shown = ", ".join(e.id or e.type + (f" '{e.label}'" if e.label else "") for e in p.values)
        tname = "Element"
    else:
        shown = ", ".join(json.dumps(v) if isinstance(v, (dict, list, str)) else repr(v) for v in p.values)
        tname = type2str(dtype)
    text = f"{p.key:<20} {tname:<8} {kind:<9}"
    if shown:
        text += f" = {shown}"
    if p.description:
        text += f"   {p.description}"
    return text


def cmd_list(args, master):
    for agent in _connect(args, master):
        skills = agent.get_skill_list()
        print(f"{agent.name} ({len(skills)} skills)")
        for label, holder in skills.items():
            print(f"  {label} ({holder.type})")
            for p in holder.ph.values():
                print(f"      {_describe_param(p)}")
    return EXIT_OK


# --- run -----------------------------------------------------------------------------------------
def _find_skill(agents, name):
    owners = [(a, a.get_skill(name)) for a in agents]
    owners = [(a, h) for a, h in owners if h is not None]
    if not owners:
        known = ", ".join(f"{a.name}: {', '.join(a.skills) or 'none'}" for a in agents)
        raise UsageError(f"no skill '{name}' ({known})")
    if len(owners) > 1:
        raise UsageError(f"several managers have '{name}' ({', '.join(a.name for a, _ in owners)}): choose one with "
                         "--manager")
    return owners[0]


def _progress_lines(msg, last, t0):
    """Lines for the nodes whose state or message changed (or whose code turned negative)."""
    lines = []
    depth = {}
    for p in msg.progress:
        depth[p.id] = depth.get(p.parent_id, -1) + 1
        key = (p.state, p.progress_message, p.progress_code if p.progress_code < 0 else 0)
        if last.get(p.id) == key:
            continue
        last[p.id] = key
        if p.parent_id == -1:
            continue
        label = p.label or p.type
        state = _STATE_NAMES.get(p.state, str(p.state))
        text = p.progress_message.strip().splitlines()[0] if p.progress_message.strip() else ""
        lines.append(f"[{time.monotonic() - t0:7.2f}] {'  ' * (depth[p.id] - 1)}{label}: {state} "
                     f"({p.progress_code}) {text}".rstrip())
    return lines


def _stamp(t0):
    return f"[{time.monotonic() - t0:7.2f}]"


def cmd_run(args, master):
    from skiros2_common.ros.graph import node_reachability

    agents = _connect(args, master)
    agent, holder = _find_skill(agents, args.skill)
    from skiros2_common.core.params import ParamHandler

    holder.ph = ParamHandler(build_params(holder, args.params))  # send only what was given
    if not agent.wait_for_monitor(args.wait):
        raise UsageError(f"No connection to {agent.name}/monitor within {args.wait:g} s, so the task's progress "
                         "could not be followed; nothing was started. Retry with a larger --wait.")
    messages = queue.Queue()
    agent.set_monitor_cb(messages.put)
    node_uri = node_reachability(agent.name).uri  # a different one later: the manager restarted
    t0 = time.monotonic()
    given = " ".join(args.params)
    tid = agent.execute(skill_list=[holder])
    if tid < 0:
        raise UsageError(f"{agent.name} refused to start {holder.type}:{holder.name}; its log says why "
                         "(rosrun rqt_console rqt_console, or the terminal of the skill manager)")
    print(f"task {tid} on {agent.name}: {holder.type}:{holder.name} {given}".rstrip(), flush=True)
    last = {}
    deadline = t0 + args.timeout if args.timeout else None
    heard = checked = time.monotonic()
    lost_since = None  # while the manager does not answer: since when we know it
    grace = 0.0  # after an outage: its length (the progress connection resumes with TCP's back-off, up to as long)
    stop_hint = f"`rosrun skiros2_skill skill stop {tid} --manager {agent.name}`"
    try:
        while True:
            try:
                msg = messages.get(timeout=0.2)
            except queue.Empty:
                msg = None
            now = time.monotonic()
            if msg is not None and msg.progress and msg.progress[0].task_id == tid:
                heard = now
                if lost_since is not None:
                    print(f"{_stamp(t0)} {agent.name} answers again", flush=True)
                    lost_since = None
                if not args.quiet:
                    for line in _progress_lines(msg, last, t0):
                        print(line, flush=True)
                root = msg.progress[0]
                if root.parent_id == -1 and abs(root.progress_code) == Progress.END and root.state in (1, 2):
                    ok = root.state == 1
                    failure = ""
                    if not ok:
                        failed = [p for p in msg.progress if p.progress_code < 0 and p.parent_id != -1]
                        if failed:
                            failure = ": " + failed[-1].progress_message.strip().splitlines()[0]
                    print(f"task {tid}: {'Success' if ok else 'Failure'}{failure}", flush=True)
                    return EXIT_OK if ok else EXIT_FAILED
            if deadline is not None and now > deadline:
                if lost_since is not None:
                    print(f"task {tid}: timeout after {args.timeout:g} s, but {agent.name} does not answer: the task "
                          f"was not preempted and may still run there ({stop_hint} once it is reachable)",
                          file=sys.stderr, flush=True)
                    return EXIT_USAGE
                agent.preempt_one(tid)
                print(f"task {tid}: timeout after {args.timeout:g} s, preempted", flush=True)
                return EXIT_FAILED
            if now - heard <= PROBE_AFTER or now - checked < 1.0:
                continue
            reach = node_reachability(agent.name, uri=node_uri)
            now = checked = time.monotonic()
            if reach.state == "unregistered":
                print(f"lost the skill manager {agent.name}: it is no longer registered with the master (it "
                      f"stopped); task {tid} ended with it", file=sys.stderr, flush=True)
                return EXIT_USAGE
            if reach.state == "refused":
                print(f"lost the skill manager {agent.name}: its node at {reach.uri} refuses connections (it stopped "
                      f"or crashed: {reach.detail}); task {tid} ended with it", file=sys.stderr, flush=True)
                return EXIT_USAGE
            if reach.uri and node_uri and reach.uri != node_uri:
                print(f"lost the skill manager {agent.name}: it restarted (its node moved from {node_uri} to "
                      f"{reach.uri}); task {tid} ended with its old process", file=sys.stderr, flush=True)
                return EXIT_USAGE
            if reach.state in ("unreachable", "no_master"):
                if lost_since is None:
                    lost_since = now
                    where = f"its node at {reach.uri}" if reach.uri else "it"
                    print(f"{_stamp(t0)} connection to {agent.name} lost: {where} does not answer ({reach.detail}); "
                          f"task {tid} may still run there. Waiting up to {args.link_timeout:g} s for it to come "
                          "back", flush=True)
                elif now - lost_since > args.link_timeout:
                    print(f"task {tid}: no connection to {agent.name} for {now - heard:.0f} s (the network to its "
                          "host is down, or the host is off): the task may still run there and its end is unknown; "
                          f"{stop_hint} once it is reachable", file=sys.stderr, flush=True)
                    return EXIT_USAGE
                continue
            if lost_since is not None:
                print(f"{_stamp(t0)} {agent.name} answers again; following task {tid}", flush=True)
                grace = now - heard
                heard = now
                lost_since = None
            if now - heard > SILENCE + grace:
                print(f"task {tid}: no progress heard for {now - heard:.0f} s although {agent.name} answers (a "
                      "running task reports at least once a second): its end was missed or the manager is blocked; "
                      "see its log", file=sys.stderr, flush=True)
                return EXIT_USAGE
    except KeyboardInterrupt:
        if lost_since is not None or node_reachability(agent.name, uri=node_uri).state != "ok":
            print(f"task {tid}: interrupted; {agent.name} does not answer, so the task was not preempted and may "
                  f"still run there ({stop_hint} once it is reachable)", flush=True)
            return EXIT_USAGE
        agent.preempt_one(tid)
        print(f"task {tid}: interrupted, preempted", flush=True)
        return EXIT_FAILED


# --- stop ----------------------------------------------------------------------------------------
def cmd_stop(args, master):
    agents = _connect(args, master)
    tid = -1 if args.id is None else args.id
    done = False
    for agent in agents:
        if tid == -1:
            if agent.preempt_all():
                print(f"{agent.name}: preempted every task")
                done = True
        elif agent.preempt_one(tid) >= 0:
            print(f"{agent.name}: preempted task {tid}")
            done = True
            break
    if not done:
        print(f"no task {tid} to preempt" if tid != -1 else "nothing preempted", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


# --- main ----------------------------------------------------------------------------------------
def make_parser():
    parser = argparse.ArgumentParser(
        prog="skill", description="List, run and stop the skills of SkiROS2 skill managers.",
        epilog="Exit codes: 0 success, 1 the skill failed / was preempted / timed out, 2 usage or connection error.")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--manager", "-m", help="the skill manager (node name, e.g. /test_robot; default: the only "
                                                "one, or every one for list and stop)")
    common.add_argument("--wait", type=float, default=5.0, help="seconds to wait for the manager (default 5)")
    sub = parser.add_subparsers(dest="command", metavar="{list,run,stop}")
    sub.required = True
    p_list = sub.add_parser("list", parents=[common], help="the skills and their parameters")
    p_list.set_defaults(func=cmd_list)
    p_run = sub.add_parser("run", parents=[common], help="start a skill and follow its progress",
                           description="Start SKILL (an implementation label such as 'wait', or a type such as "
                                       "'Wait') with the given parameters and print its progress until it ends.")
    p_run.add_argument("skill", help="implementation label (e.g. wait) or type (e.g. Wait)")
    p_run.add_argument("params", nargs="*", metavar="Key=value",
                       help="parameters, e.g. Duration=2.0 Object=skiros:Product-3 Table='{\"a\": 1}'")
    p_run.add_argument("--timeout", type=float, default=None, help="preempt the skill after S seconds (exit 1)")
    p_run.add_argument("--quiet", "-q", action="store_true", help="print only the outcome")
    p_run.add_argument("--link-timeout", type=float, default=LINK_TIMEOUT, metavar="S",
                       help="seconds to wait for a manager that stopped answering (network down) before giving "
                            f"up (exit 2; default {LINK_TIMEOUT:g})")
    p_run.set_defaults(func=cmd_run)
    p_stop = sub.add_parser("stop", parents=[common], help="preempt a task (default: every task)")
    p_stop.add_argument("id", nargs="?", type=int, default=None, help="the task id (default: every task)")
    p_stop.set_defaults(func=cmd_stop)
    return parser


def main(argv=None):
    args = make_parser().parse_args(sys.argv[1:] if argv is None else argv)
    import rosgraph
    import rospy

    master = rosgraph.Master("/skill_cli")
    try:
        master.getPid()
    except Exception:
        print(f"skill: no ROS master at {rosgraph.get_master_uri()} (start roscore or roslaunch skiros2 "
              "skiros.launch)", file=sys.stderr)
        return EXIT_USAGE
    rospy.init_node("skill_cli", anonymous=True, disable_signals=True)
    try:
        return args.func(args, master)
    except UsageError as exc:
        print(f"skill: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return EXIT_FAILED
    finally:
        rospy.signal_shutdown("done")
