"""ROS side of the world model: the server node, client interfaces (OntologyInterface, WorldModelInterface), tools."""
