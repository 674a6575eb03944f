"""The skill layer on ROS: the skill manager node, its client interfaces, discovery and the ``skill`` CLI.

- ``utils``: SkillHolder (from ``core.skill_holder``, the original's import path) and its message form
- ``skill_manager``: SkillManagerNode (the node) and SkillManager (the core manager with the ROS defaults)
- ``command_server``: the node's services ``~command`` and ``~get_skills``
- ``progress``: the ``~monitor`` messages (TreeProgress of one task), encoded fast, and the node's progress topics
- ``skill_manager_interface``: SkillManagerInterface, the client of one manager
- ``skill_layer_interface``: SkillLayerInterface, the client of every manager found by discovery
- ``discovery_interface``: DiscoverableNode and DiscoveryInterface (``/skill_managers/*``)
- ``cli``: the ``rosrun skiros2_skill skill`` command
"""
