"""Plain-Python core of the world model (no rospy): the ontology store, individuals, resolution, reasoner host."""
