"""The life of a long-running SkiROS2 node: init, start, run until SIGINT/SIGTERM, shut down.

rospy's own signal handling is off (``disable_signals``), so that the node's ``shutdown()`` runs while rospy
still works (a skill manager removes its skills from the world model, a task manager stops its planner).
"""

import signal
import threading
import traceback

import skiros2_common.tools.logger as log


def run_node(name, start, argv=None, expected=(), tag="node"):
    """Runs a node until it is asked to stop; returns the process exit code.

    Args:
        name: the default node name (``rospy.init_node``; ``__name:=`` remaps it).
        start: ``start(stop)`` builds the node and returns an object with ``shutdown()``; ``stop`` is a
            threading.Event set on SIGINT/SIGTERM (a start that waits for something may watch it).
        argv: the command line (remappings), default ``sys.argv``.
        expected: exception types of a start failure that needs no traceback (e.g. no world model).
        tag: the log tag.
    """
    import rospy

    rospy.init_node(name, argv=argv, disable_signals=True)
    stop = threading.Event()

    def _on_signal(_signum, _frame):
        stop.set()

    signal.signal(signal.SIGINT, _on_signal)
    signal.signal(signal.SIGTERM, _on_signal)
    try:
        node = start(stop)
    except expected as exc:
        log.fatal(tag, f"{rospy.get_name()} cannot start: {exc}")
        rospy.signal_shutdown("start failed")
        return 1
    except Exception as exc:
        log.fatal(tag, f"{rospy.get_name()} cannot start: {type(exc).__name__}: {exc}\n{traceback.format_exc()}")
        rospy.signal_shutdown("start failed")
        return 1
    while not stop.wait(0.5):
        if rospy.is_shutdown():
            break
    try:
        node.shutdown()
    finally:
        rospy.signal_shutdown(f"{rospy.get_name()} stopped")
    return 0
