"""The skill layer on ROS: the skill manager node, its client interfaces, discovery and the ``skill`` CLI.

- ``utils``: SkillHolder (a skill description as clients see it) and its JSON / message forms
- ``skill_manager``: SkillManager (tasks, ticker, registration in the world model) and SkillManagerNode
- ``progress``: the ``~monitor`` messages (TreeProgress of one task), encoded fast
- ``skill_manager_interface``: SkillManagerInterface, the client of one manager
- ``skill_layer_interface``: SkillLayerInterface, the client of every manager found by discovery
- ``discovery_interface``: DiscoverableNode and DiscoveryInterface (``/skill_managers/*``)
- ``cli``: the ``rosrun skiros2_skill skill`` command
"""
