"""The saved planning requests: one folder per request under the user's ROS home, never in the package.

.. code-block:: text

    $ROS_HOME/skiros2_task/                    (~/.ros/skiros2_task by default; the node's ~workspace_dir)
        requests/20260512-101502-417-0001/     one request: goal.txt, domain.pddl, p01.pddl, and
                                               plan.txt (the steps) or result.txt (why it failed)
        latest -> requests/20260512-101502-417-0001

The oldest request folders beyond ``keep`` are removed when a new one is made.

.. code-block:: python

    store = RequestStore(os.path.expanduser("~/.ros/skiros2_task"), keep=100)
    folder = store.new("(skiros:contain skiros:LargeBox-80 skiros:Product-3)")
    ...  # the planner writes domain.pddl and p01.pddl into it
    store.finish(folder, outcome)
"""

from __future__ import annotations

import itertools
import os
import shutil
import time

__all__ = ["DEFAULT_KEEP", "RequestStore"]

DEFAULT_KEEP = 100
_COUNTER = itertools.count(1)


class RequestStore:
    """The folders of the planning requests under ``root``.

    Args:
        root: the folder (made when missing).
        keep: how many request folders to keep (the newest); 0 keeps all.
    """

    def __init__(self, root, keep=DEFAULT_KEEP):
        self.root = os.path.abspath(root)
        self.keep = int(keep)
        self.requests = os.path.join(self.root, "requests")

    def new(self, goal, author=""):
        """A fresh folder for a request, holding ``goal.txt``; older folders beyond ``keep`` are removed."""
        os.makedirs(self.requests, exist_ok=True)
        now = time.time()
        stamp = time.strftime("%Y%m%d-%H%M%S", time.localtime(now)) + f"-{int(now * 1000) % 1000:03d}"
        while True:
            folder = os.path.join(self.requests, f"{stamp}-{os.getpid()}-{next(_COUNTER):04d}")
            try:
                os.mkdir(folder)
                break
            except FileExistsError:
                continue
        with open(os.path.join(folder, "goal.txt"), "w") as f:
            f.write(goal if goal.endswith("\n") else goal + "\n")
            if author:
                f.write(f"# author: {author}\n")
        self._point_latest(folder)
        self._prune()
        return folder

    def finish(self, folder, outcome):
        """Writes the outcome of a request into its folder: ``plan.txt`` (the steps) or ``result.txt``."""
        from skiros2_task.core.pipeline import CODE_FAILURE

        if outcome.code == CODE_FAILURE:
            name, text = "result.txt", f"failed ({outcome.reason}): {outcome.message}\n"
        else:
            name, text = "plan.txt", "".join(f"{s}\n" for s in outcome.steps) or "(the goal already holds)\n"
        with open(os.path.join(folder, name), "w") as f:
            f.write(text)

    @staticmethod
    def result_message(outcome, folder):
        """The AssignTask result text of an outcome, with the request folder: code 1 and 2 messages end with
        ``(request files in DIR)``; the task JSON of code 3 gets the key ``request_dir`` (readers of the tree
        ignore it)."""
        import json

        from skiros2_task.core.pipeline import CODE_TASK

        if outcome.code == CODE_TASK:
            data = json.loads(outcome.message)
            data["request_dir"] = folder
            return json.dumps(data)
        message = outcome.message.replace(f" (PDDL files in {folder})", "")
        return f"{message} (request files in {folder})"

    def latest(self):
        """The folder of the newest request, or None."""
        link = os.path.join(self.root, "latest")
        return os.path.realpath(link) if os.path.islink(link) else None

    def _point_latest(self, folder):
        link = os.path.join(self.root, "latest")
        tmp = f"{link}.{os.getpid()}.tmp"
        try:
            if os.path.lexists(tmp):
                os.remove(tmp)
            os.symlink(os.path.relpath(folder, self.root), tmp)
            os.replace(tmp, link)
        except OSError:  # a file system without symbolic links: the folders are enough
            pass

    def _prune(self):
        if self.keep <= 0:
            return
        try:
            names = sorted(os.listdir(self.requests))
        except OSError:
            return
        for name in names[:-self.keep]:
            shutil.rmtree(os.path.join(self.requests, name), ignore_errors=True)
