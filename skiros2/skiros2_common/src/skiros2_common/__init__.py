"""The shared SkiROS2 library: parameters, properties, world elements, conditions, the skill description and primitive base, serialization and tools."""
