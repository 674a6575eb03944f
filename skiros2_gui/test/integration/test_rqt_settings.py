"""The plugins keep their state through rqt's settings, which rqt stores in QSettings INI files (values come back as
text): each plugin saved into a QSettings-backed Settings and restored into a new instance, as rqt does."""

import pytest


class QSettingsGroup:
    """What rqt hands a plugin: ``qt_gui.settings.Settings`` over QSettings (INI), reduced to what plugins call."""

    def __init__(self, qsettings, group):
        self._q, self._group = qsettings, group

    def _key(self, key):
        return f"{self._group}/{key}"

    def get_settings(self, group):
        return QSettingsGroup(self._q, self._key(group))

    def set_value(self, key, value):
        self._q.setValue(self._key(key), value)

    def value(self, key, default_value=None):
        return self._q.value(self._key(key), default_value)

    def contains(self, key):
        return self._q.contains(self._key(key))


@pytest.fixture
def ini(tmp_path, qapp):
    from python_qt_binding.QtCore import QSettings

    def make():
        return QSettings(str(tmp_path / "rqt.ini"), QSettings.IniFormat)

    return make


def test_every_plugin_restores_what_it_saved_through_ini_settings(ini, ros_node, qtbot):
    from skiros2_gui.gui import Skiros
    from skiros2_gui.host.context import HostContext

    first = Skiros(HostContext())
    widget = first.widget
    qtbot.addWidget(widget)
    widget.tabs.setCurrentIndex(2)
    widget.skills.advanced.setChecked(True)
    widget.skills.recent.used("/test_robot", "wait")
    widget.skills.recent.used("/second_robot", "gui_step")
    widget.world_model.scene_file.setText("kitchen.turtle")
    widget.logs.include.setText("pick, place")
    widget.logs.exclude.setText("Idle")
    q = ini()
    first.save_settings(QSettingsGroup(q, "plugin"), QSettingsGroup(q, "instance"))
    q.sync()
    first.shutdown_plugin()

    second = Skiros(HostContext())
    qtbot.addWidget(second.widget)
    q = ini()                                       # read back from the file: INI values are text now
    second.restore_settings(QSettingsGroup(q, "plugin"), QSettingsGroup(q, "instance"))
    w = second.widget
    try:
        assert w.tabs.currentIndex() == 2
        assert w.skills.advanced.isChecked()
        assert list(w.skills.recent) == [("/second_robot", "gui_step"), ("/test_robot", "wait")]
        assert w.world_model.scene_file.text() == "kitchen.turtle"
        assert (w.logs.include.text(), w.logs.exclude.text()) == ("pick, place", "Idle")
        assert not w.logs.save_logs.isChecked()
    finally:
        second.shutdown_plugin()
