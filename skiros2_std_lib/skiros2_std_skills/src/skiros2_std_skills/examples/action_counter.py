"""Example: a ROS action as a skill, with PrimitiveActionClient.

``action_counter`` runs the ``actionlib/Test`` action of the ``count_action_server`` node of this package:
the goal is the ``Target`` param, each feedback (the count so far) goes into the ``Count`` param and the
progress message, the result decides success or failure, and preempting the skill cancels the goal.

Try it with a skill manager (``skill_list: [action_counter]``) next to
``rosrun skiros2_std_skills count_action_server``, or drive it by hand as the tests do::

    rospy.init_node("demo")
    skill = action_counter()
    skill.init(None)                  # no world model needed: the skill has no Element params
    skill.reset()
    skill.specifyParam("Target", 5)
    if skill.start() == State.Running:
        while skill.tick() == State.Running:
            rospy.sleep(0.05)
    print(skill.progress_msg, skill.params["Count"].value)   # Counted to 5 5
"""

import actionlib
from actionlib.msg import TestAction, TestGoal
from actionlib_msgs.msg import GoalStatus

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_std_skills.action_client_primitive import PrimitiveActionClient, goal_status_name


class ActionCounter(SkillDescription):
    """Count to ``Target`` on an actionlib/Test action server; ``Count`` follows the server's feedback."""

    def createDescription(self):
        self.addParam("Target", 10, ParamTypes.Required, description="the number to count to (the goal)")
        self.addParam("Count", int, ParamTypes.Optional, description="output: the last count the server reported")
        self.addParam("Server", "count", ParamTypes.Optional, description="name of the action server")


class action_counter(PrimitiveActionClient):
    """ActionCounter on the ``count_action_server`` node: goal from params, feedback into params and progress."""

    def createDescription(self):
        self.setDescription(ActionCounter(), self.__class__.__name__)

    def buildClient(self):
        # built at every start (build_client_onstart = True), so the Server param may change between runs
        return actionlib.SimpleActionClient(self.params["Server"].value, TestAction)

    def buildGoal(self):
        return TestGoal(goal=self.params["Target"].value)

    def onFeedback(self, msg):
        self.params["Count"].value = msg.feedback
        return self.step(f"Count {msg.feedback}/{self.params['Target'].value}")

    def onDone(self, status, result):
        if status == GoalStatus.SUCCEEDED:
            self.params["Count"].value = result.result
            return self.success(f"Counted to {result.result}")
        return self.fail(f"Counting {goal_status_name(status)}: {self.client.get_goal_status_text()}", -1)
