"""The action example's skill: ``test_action_skill`` runs the ``actionlib/TestAction`` of ``test_action_server``.

``InputParam`` is the goal (the number the server starts counting from); each feedback (the count so far) is
written into ``OutputParam`` and shown as the progress message; the result ends the skill (success when the
server succeeded, with ``OutputParam`` = the result). Preempting the skill cancels the goal on the server
(:class:`~skiros2_std_skills.action_client_primitive.PrimitiveActionClient` does that).
"""

import actionlib
from actionlib.msg import TestAction, TestGoal
from actionlib_msgs.msg import GoalStatus

from skiros2_common.core.params import ParamTypes
from skiros2_skill.core.skill import SkillDescription
from skiros2_std_skills.action_client_primitive import PrimitiveActionClient, goal_status_name

__all__ = ["ActionSkillDescription", "test_action_skill"]

#: The action the example server offers (the original's name).
ACTION_NAME = "/test_action_server"


class ActionSkillDescription(SkillDescription):
    """An integer goal in, the server's integer feedback out."""

    def createDescription(self):
        # =======Params=========
        self.addParam("InputParam", 0, ParamTypes.Required, description="the goal: the number to count from")
        self.addParam("OutputParam", 0, ParamTypes.Optional, description="output: the last count of the server")


class test_action_skill(PrimitiveActionClient):
    """Connects to ``/test_action_server``: goal ``InputParam``, feedback into ``OutputParam``."""

    def createDescription(self):
        self.setDescription(ActionSkillDescription(), self.__class__.__name__)

    def buildClient(self):
        return actionlib.SimpleActionClient(ACTION_NAME, TestAction)

    def buildGoal(self):
        return TestGoal(goal=self.params["InputParam"].value)

    def onFeedback(self, msg):
        self.params["OutputParam"].value = msg.feedback
        return self.step(f"{self.params['OutputParam'].value}")

    def onDone(self, status, result):
        if status == GoalStatus.SUCCEEDED:
            self.params["OutputParam"].value = result.result
            return self.success(f"Finished. State: SUCCEEDED Result: {result.result}")
        return self.fail(f"Finished. State: {goal_status_name(status)} ({self.client.get_goal_status_text()})", -1)
