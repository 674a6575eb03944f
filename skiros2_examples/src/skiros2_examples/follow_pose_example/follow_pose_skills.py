"""The compound skill of the follow pose example.

``follow_pose``::

    SerialStar
      SerialStar                              make three poses (unless given)
        PoseGenerator         Pose  (1, 0, 0)
        PoseGenerator         Pose2 (1, 1, 1)
        PoseGenerator         Pose3 (0, 2, 2)
      ParallelFs                              ends when the followers end; the mover is then preempted
        pose_circle_mover     Pose turns around z
        SerialStar
          pose_follower_two_axis    Pose2 follows Pose on x and y
          pose_follower_three_axis  Pose2 follows Pose
          pose_follower_one_axis    Pose2 follows Pose3 on z
          pose_follower_three_axis  Pose2 follows Pose3
"""

from skiros2_common.core.params import ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_skill.core.skill import ParallelFs, SerialStar, SkillBase, SkillDescription

__all__ = ["FollowPose", "follow_pose"]


class FollowPose(SkillDescription):
    """Pose2 follows Pose (turning around z), then goes to Pose3; poses not given are created."""

    def createDescription(self):
        # =======Params=========
        self.addParam("Pose", Element("skiros:TransformationPose"), ParamTypes.Optional)
        self.addParam("Pose2", Element("skiros:TransformationPose"), ParamTypes.Optional)
        self.addParam("Pose3", Element("skiros:TransformationPose"), ParamTypes.Optional)


class follow_pose(SkillBase):
    """The tree in the module docstring."""

    def createDescription(self):
        self.setDescription(FollowPose(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        skill(
            self.skill(SerialStar())(
                self.skill("PoseGenerator", "", specify={"x": 1.0, "y": 0.0, "z": 0.0}),
                self.skill("PoseGenerator", "", specify={"x": 1.0, "y": 1.0, "z": 1.0}, remap={"Pose": "Pose2"}),
                self.skill("PoseGenerator", "", specify={"x": 0.0, "y": 2.0, "z": 2.0}, remap={"Pose": "Pose3"}),
            ),
            self.skill(ParallelFs())(
                self.skill("PoseMover", "pose_circle_mover", specify={"Direction": 2}),
                self.skill(SerialStar())(
                    self.skill("PoseFollowerTwoAxis", "pose_follower_two_axis", specify={"Axis1": 0.0, "Axis2": 1.0}),
                    self.skill("PoseFollowerThreeAxis", "pose_follower_three_axis"),
                    self.skill("PoseFollowerOneAxis", "pose_follower_one_axis", specify={"Axis": 2.0},
                               remap={"Pose": "Pose3"}),
                    self.skill("PoseFollowerThreeAxis", "pose_follower_three_axis", remap={"Pose": "Pose3"}),
                ),
            ),
        )
