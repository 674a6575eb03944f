"""The SkiROS2 standard reasoners: the spatial reasoner (tf publishing and following, Allen interval relations)."""
