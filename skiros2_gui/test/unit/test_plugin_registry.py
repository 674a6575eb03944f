"""plugin.xml exports the four plugins; names resolve as rqt_gui -s resolves them (gui.skiros is the combined one)."""

import os

import pytest

from skiros2_gui.core.plugin_registry import PluginNotFound, find_plugins, load_plugin_class, read_plugin_xml

PLUGIN_XML = os.path.join(os.path.dirname(__file__), "..", "..", "plugin.xml")


@pytest.fixture(scope="module")
def descriptors():
    return read_plugin_xml(PLUGIN_XML, "skiros2_gui")


def test_plugin_xml_exports_the_original_name_and_the_single_views(descriptors):
    types = {d.class_type for d in descriptors}
    assert types == {"skiros2_gui.gui.Skiros", "skiros2_gui.plugins.SkillsPlugin",
                     "skiros2_gui.plugins.WorldModelPlugin", "skiros2_gui.plugins.LogsPlugin"}
    for d in descriptors:
        cls = load_plugin_class(d)
        for method in ("shutdown_plugin", "save_settings", "restore_settings"):
            assert callable(getattr(cls, method))


@pytest.mark.parametrize("name, expected", [
    ("gui.skiros", "skiros2_gui.gui.Skiros"),          # rqt_gui -s gui.skiros, as with the original
    ("Skiros", "skiros2_gui.gui.Skiros"),
    ("skills", "skiros2_gui.plugins.SkillsPlugin"),
    ("world", "skiros2_gui.plugins.WorldModelPlugin"),
    ("skiros2_gui/SkirosLogs", "skiros2_gui.plugins.LogsPlugin"),
])
def test_names_resolve_like_rqt(descriptors, name, expected):
    assert find_plugins(descriptors, name).class_type == expected


def test_rqt_substring_rule_finds_gui_skiros_uniquely(descriptors):
    # rqt itself uses only the substring rule (no exact-match preference): gui.skiros must match one plugin
    matches = [d for d in descriptors if "gui.skiros" in d.plugin_id.lower() or "gui.skiros" in d.full_name.lower()]
    assert [d.class_type for d in matches] == ["skiros2_gui.gui.Skiros"]


@pytest.mark.parametrize("name, text", [("nothing", "No plugin matches"), ("plugins.", "matches several")])
def test_unknown_or_ambiguous_names_list_the_plugins(descriptors, name, text):
    with pytest.raises(PluginNotFound, match=text) as info:
        find_plugins(descriptors, name)
    assert "skiros2_gui/SkirosWorldModel" in str(info.value)
