"""A skill library for the engine's tests, written as a library for the original SkiROS2 would be.

``journal.EVENTS`` records what the skills did: ``(event, name)`` tuples, event in start, execute, preempt, end.
"""
