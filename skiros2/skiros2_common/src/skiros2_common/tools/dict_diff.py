"""Compare two dictionaries by key."""

__all__ = ["DictDiffer"]


class DictDiffer:
    """The keys added, removed, changed and unchanged between a past and a current dictionary."""

    def __init__(self, current_dict, past_dict):
        """Compare ``current_dict`` to ``past_dict`` (both mappings)."""
        self.current_dict = current_dict
        self.past_dict = past_dict
        self._current_keys = set(current_dict)
        self._past_keys = set(past_dict)
        self._common = self._current_keys & self._past_keys

    def added(self):
        """Return the set of keys in the current dict only."""
        return self._current_keys - self._common

    def removed(self):
        """Return the set of keys in the past dict only."""
        return self._past_keys - self._common

    def changed(self):
        """Return the set of keys in both whose values differ."""
        return {k for k in self._common if self.past_dict[k] != self.current_dict[k]}

    def unchanged(self):
        """Return the set of keys in both whose values are equal."""
        return {k for k in self._common if self.past_dict[k] == self.current_dict[k]}
