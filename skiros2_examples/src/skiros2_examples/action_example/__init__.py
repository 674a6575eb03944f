"""The action example: a ROS action as a SkiROS2 skill (``test_action_skill``, a PrimitiveActionClient).

The node ``test_action_server`` (``rosrun skiros2_examples test_action_server``) counts from the goal up to 20;
the skill sends ``InputParam`` as the goal and writes each feedback into ``OutputParam``. Launch:
``action_example.launch``.
"""
