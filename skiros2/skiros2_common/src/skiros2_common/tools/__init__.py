"""Plain-Python helpers shared by SkiROS2 packages: logging, ids, timing, dict diffs, decorators and plugin loading."""
