"""The pybullet simulator of the examples: a mobile Panda (or several) in a world of workstations, containers and
objects described by a YAML file, standing in for real hardware.

``core/`` is plain Python on pybullet (no rospy): the world file, the robot's URDF, the simulation with its
controllers and grasps. ``ros/`` is the node (``rosrun skiros2_examples pybullet_sim``) that serves it to ROS.
pybullet is imported only where a simulation is built, so that loading ``skiros2_examples`` as a skill library
does not load it.
"""
