"""The simulator's plain-Python core (no rospy): world files, robot URDF, simulation, controllers, grasps."""
