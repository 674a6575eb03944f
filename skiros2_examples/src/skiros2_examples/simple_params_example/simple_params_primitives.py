"""Primitives of the simple params example: a trajectory producer and a consumer sharing one blackboard key.

The producer's "planning" runs in a worker thread, as a slow planner would; parameters may only be written in
``execute`` (the engine merges them into the blackboard after each tick), so the thread hands each trajectory
over through a one-slot queue and ``execute`` adds it to the ``Trajectory`` values. The value list is shared by
every node that reads the key, so the consumer's ``pop(0)`` takes the trajectory off the blackboard.
"""

import queue
import random
import threading

from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_skill.core.skill import SkillDescription

__all__ = ["TrajectoryConsumer", "TrajectoryGenerator", "trajectory_consumer", "trajectory_generator"]


# ================================================================================================
# Descriptions
# ================================================================================================
class TrajectoryGenerator(SkillDescription):
    """Produces trajectories (dicts) into ``Trajectory``; sets ``Shutdown`` when it produced the last one."""

    def createDescription(self):
        # =======Params=========
        self.addParam("Trajectory", dict, ParamTypes.Optional,
                      description="output: the trajectories not consumed yet, oldest first")
        self.addParam("Shutdown", False, ParamTypes.Optional, description="output: true once all are produced")


class TrajectoryConsumer(SkillDescription):
    """Consumes ``Trajectory`` values one per tick, oldest first, until ``Shutdown`` is true."""

    def createDescription(self):
        # =======Params=========
        # Optional, not Required as in the original: when the consumer starts next to the producer, the first
        # trajectory may not be planned yet, and a Required parameter without value fails the start here.
        self.addParam("Trajectory", dict, ParamTypes.Optional, description="input: the trajectories to consume")
        self.addParam("Shutdown", bool, ParamTypes.Required, description="input: stop once nothing is left")


# ================================================================================================
# Implementations
# ================================================================================================
class trajectory_generator(PrimitiveBase):
    """Plans ``iterations`` fake trajectories in a worker thread, the first at once, then one every ``period`` s.

    Each is a dict ``{"Trajectory": [5 random floats]}`` added to the ``Trajectory`` values in the tick after the
    worker produced it; when the worker is done and everything was handed over, ``Shutdown`` becomes true and the
    skill succeeds. Preempting (or any end) stops the worker.
    """

    iterations = 2
    period = 1.0
    points = 5

    def createDescription(self):
        self.setDescription(TrajectoryGenerator(), self.__class__.__name__)

    def onStart(self):
        self._produced = 0
        self._planned = queue.Queue(1)
        self._stop = threading.Event()
        self._worker_done = threading.Event()
        self._worker = threading.Thread(target=self._plan, name=f"{self.__class__.__name__}_worker", daemon=True)
        self._worker.start()
        return True

    def _plan(self):
        """The worker: one trajectory per period, each handed over through the one-slot queue."""
        try:
            for i in range(self.iterations):
                if i and self._stop.wait(self.period):  # "planning" the next one takes a period
                    return
                trajectory = [random.random() for _ in range(self.points)]
                while not self._stop.is_set():
                    try:
                        self._planned.put(trajectory, timeout=0.1)
                        break
                    except queue.Full:
                        continue
        finally:
            self._worker_done.set()

    def execute(self):
        # what the worker planned first: it set "done" only after its last put, so nothing is lost
        done = self._worker_done.is_set()
        try:
            trajectory = {"Trajectory": self._planned.get_nowait()}
        except queue.Empty:
            if done:
                self.params["Shutdown"].setValue(True)
                return self.success(f"Done: {self._produced} trajectories produced")
            return self.step("Planning...")
        self._produced += 1
        self.params["Trajectory"].addValue(trajectory)
        return self.step(f"Added trajectory: {trajectory}")

    def onEnd(self):
        self._stop.set()
        return True


class trajectory_consumer(PrimitiveBase):
    """Consumes one ``Trajectory`` value per tick (the oldest); succeeds when none is left and ``Shutdown`` is set."""

    def createDescription(self):
        self.setDescription(TrajectoryConsumer(), self.__class__.__name__)

    def execute(self):
        if self.params["Trajectory"].isSpecified():
            trajectory = self.params["Trajectory"].getValues().pop(0)
            return self.step(f"Consumed trajectory: {trajectory}")
        if self.params["Shutdown"].value:
            return self.success("Done")
        return self.step("Waiting for a trajectory")
