"""``--help`` for ROS nodes, which take their settings as private parameters (``_name:=value``), not options."""

import sys


def exit_if_help(usage, doc, argv=None):
    """Prints ``usage`` and ``doc`` and exits with 0 when the arguments ask for help (``-h``/``--help``).

    Call it before ``rospy.init_node``, so that help needs no ROS master.
    """
    args = (sys.argv if argv is None else argv)[1:]
    if "-h" in args or "--help" in args:
        print(f"usage: {usage}\n\n{(doc or '').strip()}")
        sys.exit(0)
