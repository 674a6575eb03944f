"""The compound skill of the simple params example: producer and consumer side by side (ParallelFf)."""

from skiros2_skill.core.skill import ParallelFf, SkillBase, SkillDescription

__all__ = ["TrajectoryCoordinator", "trajectory_coordinator"]


class TrajectoryCoordinator(SkillDescription):
    """Runs a trajectory producer and a consumer in parallel; they share ``Trajectory`` and ``Shutdown``."""

    def createDescription(self):
        pass


class trajectory_coordinator(SkillBase):
    """ParallelFf of any ``TrajectoryGenerator`` and any ``TrajectoryConsumer``: succeeds when both did."""

    def createDescription(self):
        self.setDescription(TrajectoryCoordinator(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(ParallelFf())
        skill(
            self.skill("TrajectoryGenerator", ""),
            self.skill("TrajectoryConsumer", ""),
        )
