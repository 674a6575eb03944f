"""Plugin settings: rqt's ``Settings`` interface over a JSON file, and readers that accept what rqt stores.

rqt hands every plugin two ``qt_gui.settings.Settings`` objects (plugin-wide and per instance) in
``save_settings`` / ``restore_settings``. rqt keeps them in a QSettings INI file, so a value written as a
bool or a list may come back as the text ``"true"`` or as a single string. The plugins of this package
therefore write scalars as they are and structured values as JSON text, and read everything through
:func:`read_bool`, :func:`read_int`, :func:`read_float`, :func:`read_str` and :func:`read_json`, which
accept both forms.

Where rqt is absent, the standalone host gives the plugins :class:`Settings` objects of a
:class:`JsonSettingsStore` (one JSON file), with the same methods as rqt's.
"""

from __future__ import annotations

import json
import os
import tempfile
import threading

__all__ = ["JsonSettingsStore", "Settings", "default_settings_path", "read_bool", "read_float", "read_int",
           "read_json", "read_str"]


def default_settings_path():
    """``$XDG_CONFIG_HOME/skiros2/skiros_gui.json`` (``~/.config/skiros2/skiros_gui.json``)."""
    base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    return os.path.join(base, "skiros2", "skiros_gui.json")


class SettingsFileError(Exception):
    """The settings file exists but cannot be read as settings (the message says which file and why)."""


class JsonSettingsStore:
    """Nested groups of key/value pairs kept in one JSON file.

    Args:
        path: the file; it is created (with its folder) on :meth:`save`.

    Raises:
        SettingsFileError: the file exists but is not a JSON object (nothing is overwritten until
            :meth:`save` is called).
    """

    def __init__(self, path):
        self.path = path
        self._lock = threading.RLock()
        self._data = {}
        if os.path.exists(path):
            try:
                with open(path, encoding="utf-8") as f:
                    data = json.load(f)
            except (OSError, ValueError) as exc:
                raise SettingsFileError(f"Cannot read the settings file {path}: {exc}. Move it away or start "
                                        f"with --clear-config.") from None
            if not isinstance(data, dict):
                raise SettingsFileError(f"The settings file {path} does not hold a JSON object. Move it away "
                                        f"or start with --clear-config.")
            self._data = data

    def root(self):
        """The top-level :class:`Settings`."""
        return Settings(self, "")

    def clear(self):
        with self._lock:
            self._data = {}

    def save(self):
        """Writes the file atomically (a temporary file renamed over it)."""
        with self._lock:
            text = json.dumps(self._data, indent=1, sort_keys=True)
        folder = os.path.dirname(os.path.abspath(self.path))
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".skiros_gui.", dir=folder)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(tmp, self.path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    # --- used by Settings: the file maps a group path ("a/b") to that group's values ---------------
    def _values(self, group, create=False):
        values = self._data.get(group)
        if not isinstance(values, dict):
            if not create:
                return None
            values = self._data[group] = {}
        return values

    def _child_groups(self, group):
        prefix = group + "/" if group else ""
        return {g[len(prefix):].split("/", 1)[0] for g in self._data if g.startswith(prefix) and g != group and g}


class Settings:
    """A group of a :class:`JsonSettingsStore`, with the methods of rqt's ``qt_gui.settings.Settings``."""

    def __init__(self, store, group):
        self._store = store
        self._group = group

    def get_settings(self, group):
        return Settings(self._store, f"{self._group}/{group}" if self._group else group)

    def all_keys(self):
        keys = list(self.child_keys())
        for g in self.child_groups():
            keys += [f"{g}/{k}" for k in self.get_settings(g).all_keys()]
        return keys

    def child_groups(self):
        with self._store._lock:
            return sorted(self._store._child_groups(self._group))

    def child_keys(self):
        with self._store._lock:
            values = self._store._values(self._group)
            return sorted(values) if values else []

    def contains(self, key):
        with self._store._lock:
            values = self._store._values(self._group)
            return values is not None and key in values

    def remove(self, key):
        with self._store._lock:
            values = self._store._values(self._group)
            if values is not None:
                values.pop(key, None)

    def set_value(self, key, value):
        """Stores a JSON-able value (str, bool, int, float, None, lists and dicts of them)."""
        json.dumps(value)  # refuse what the file cannot hold, at the call that tried it
        with self._store._lock:
            self._store._values(self._group, create=True)[key] = value

    def value(self, key, default_value=None):
        with self._store._lock:
            values = self._store._values(self._group)
            if values is None or key not in values:
                return default_value
            return values[key]


# --- readers that accept rqt's INI forms -------------------------------------------------------------
def read_str(settings, key, default=""):
    value = settings.value(key, None)
    if value is None:
        return default
    if isinstance(value, (list, tuple)):
        return ",".join(str(v) for v in value)
    return str(value)


def read_bool(settings, key, default=False):
    value = settings.value(key, None)
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)):
        return bool(value)
    if isinstance(value, str):
        lowered = value.strip().lower()
        if lowered in ("true", "1", "yes", "on"):
            return True
        if lowered in ("false", "0", "no", "off"):
            return False
    return default


def read_int(settings, key, default=0):
    value = settings.value(key, None)
    if isinstance(value, bool):
        return default
    try:
        return int(value)
    except (TypeError, ValueError):
        return default


def read_float(settings, key, default=0.0):
    value = settings.value(key, None)
    if isinstance(value, bool):
        return default
    try:
        return float(value)
    except (TypeError, ValueError):
        return default


def read_json(settings, key, default=None):
    """A value written as JSON text (or, from this package's own store, the value itself)."""
    value = settings.value(key, None)
    if value is None:
        return default
    if isinstance(value, str):
        try:
            return json.loads(value)
        except ValueError:
            return default
    return value
