"""The host's settings file offers rqt's Settings interface; the readers accept rqt's INI forms."""

import json

import pytest

from skiros2_gui.core.settings import (
    JsonSettingsStore,
    SettingsFileError,
    read_bool,
    read_float,
    read_int,
    read_json,
    read_str,
)


def test_groups_keys_and_values_round_trip_through_the_file(tmp_path):
    path = tmp_path / "sub" / "gui.json"
    store = JsonSettingsStore(str(path))
    root = store.root()
    plugin = root.get_settings("plugin__skiros2_gui__Skiros__1")
    plugin.set_value("current_tab", 2)
    task = plugin.get_settings("task")
    task.set_value("recent", json.dumps([["/test_robot", "wait"]]))
    task.set_value("advanced", True)
    store.save()

    again = JsonSettingsStore(str(path)).root()
    plugin = again.get_settings("plugin__skiros2_gui__Skiros__1")
    assert plugin.value("current_tab") == 2
    assert plugin.child_groups() == ["task"]
    assert plugin.get_settings("task").child_keys() == ["advanced", "recent"]
    assert sorted(plugin.all_keys()) == ["current_tab", "task/advanced", "task/recent"]
    assert read_json(plugin.get_settings("task"), "recent") == [["/test_robot", "wait"]]
    assert plugin.contains("current_tab") and not plugin.contains("nothing")
    plugin.remove("current_tab")
    assert plugin.value("current_tab", "default") == "default"


def test_a_value_the_file_cannot_hold_is_refused_at_once(tmp_path):
    settings = JsonSettingsStore(str(tmp_path / "s.json")).root()
    with pytest.raises(TypeError):
        settings.set_value("x", object())


def test_a_broken_settings_file_is_reported_not_overwritten(tmp_path):
    path = tmp_path / "s.json"
    path.write_text("{not json")
    with pytest.raises(SettingsFileError, match="--clear-config"):
        JsonSettingsStore(str(path))
    assert path.read_text() == "{not json"


class IniLike:
    """What rqt's QSettings INI files give back: text for everything."""

    def __init__(self, values):
        self.values = values

    def value(self, key, default_value=None):
        return self.values.get(key, default_value)


@pytest.mark.parametrize("stored, expected", [("true", True), ("false", False), (True, True), ("1", True),
                                              (None, "default"), ("maybe", "default")])
def test_read_bool_accepts_rqt_forms(stored, expected):
    settings = IniLike({} if stored is None else {"b": stored})
    assert read_bool(settings, "b", "default") == expected


def test_readers_of_numbers_text_and_json():
    settings = IniLike({"i": "3", "f": "0.1", "s": ["a", "b"], "j": '{"k": [1]}', "bad": "x"})
    assert read_int(settings, "i") == 3 and read_int(settings, "bad", 7) == 7
    assert read_float(settings, "f") == 0.1
    assert read_str(settings, "s") == "a,b"
    assert read_json(settings, "j") == {"k": [1]}
    assert read_json(settings, "bad", []) == []
