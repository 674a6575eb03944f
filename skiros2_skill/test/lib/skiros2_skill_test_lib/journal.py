"""What the test skills did, in order: ``(event, name)``; tests clear it."""

EVENTS = []


def record(event, name):
    EVENTS.append((event, name))


def events(name=None, event=None):
    """The recorded events, filtered by skill name and/or event."""
    return [(e, n) for e, n in EVENTS if (name is None or n == name) and (event is None or e == event)]


def clear():
    del EVENTS[:]
