"""The SkiROS2 world model: an RDF/OWL knowledge graph of ontologies and scene individuals served over ROS, its client interfaces and tools."""
