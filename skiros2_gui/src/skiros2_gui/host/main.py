"""The standalone host: runs the package's rqt plugins where rqt is not installed.

    rosrun skiros2_gui skiros_gui [-s NAME] [--settings FILE] [--clear-config] [--list]

It opens the plugin ``NAME`` (matched as ``rqt_gui -s NAME`` matches: ``gui.skiros`` or ``Skiros`` is the
combined GUI, the default; ``skills``, ``world``, ``logs`` the single views) in a main window at once, then
connects to ROS in the background: the window says what it waits for (the ROS master, the world model, a
skill manager) until it is there. Further plugins open from the *Plugins* menu as dock widgets. The plugins'
settings (rqt's ``save_settings``/``restore_settings``) and the window layout are kept in one JSON file
(default ``~/.config/skiros2/skiros_gui.json``), written when the window closes. Ctrl-C in the terminal
closes the window like the close button (settings saved).
"""

from __future__ import annotations

import argparse
import base64
import gc
import os
import signal
import sys
import threading

from python_qt_binding.QtCore import Qt, QTimer
from python_qt_binding.QtWidgets import QAction, QApplication, QDockWidget, QMainWindow, QMessageBox

import skiros2_common.tools.logger as log
from skiros2_gui.core.plugin_registry import PluginNotFound, find_plugins, load_plugin_class, read_plugin_xml
from skiros2_gui.core.settings import JsonSettingsStore, SettingsFileError, default_settings_path, read_json, read_str
from skiros2_gui.host.context import HostContext
from skiros2_gui.resources import icon

__all__ = ["HostWindow", "main"]

_TAG = "skiros_gui"


def plugin_xml_path():
    """The installed package's plugin.xml."""
    import rospkg

    return os.path.join(rospkg.RosPack().get_path("skiros2_gui"), "plugin.xml")


def _descriptors():
    return read_plugin_xml(plugin_xml_path(), "skiros2_gui")


def start_ros_node(argv, name="skiros_gui"):
    """Makes this process a ROS node in the background (``rospy.init_node`` waits for a master that is not up;
    the window must not). Nothing happens when the process already is a node (rqt, tests)."""
    import rospy

    if rospy.core.is_initialized():
        return None

    def init():
        try:
            rospy.init_node(name, anonymous=True, disable_signals=True, argv=argv)
        except Exception as exc:  # noqa: BLE001 - said in the log; the window shows "waiting for the master"
            if not rospy.core.is_shutdown():  # else the window was closed while waiting for the master: nothing failed
                log.error(_TAG, f"Cannot start the ROS node: {exc}")

    thread = threading.Thread(target=init, name="skiros_gui-init_node", daemon=True)
    thread.start()
    return thread


def _tidy(text):
    return text.replace("/", "__").replace(" ", "_")


class HostWindow(QMainWindow):
    """A main window holding one plugin, plus plugins opened from the menu as docks.

    Args:
        descriptor: the main plugin (a PluginDescriptor).
        store: a JsonSettingsStore.
        descriptors: every plugin of the package (the Plugins menu).
        argv: the plugin's arguments.
    """

    def __init__(self, descriptor, store, descriptors=(), argv=()):
        super().__init__()
        self.store = store
        self.descriptor = descriptor
        self.descriptors = list(descriptors) or [descriptor]
        self.instances = []            # (descriptor, serial, context, plugin, dock or None)
        self.setWindowIcon(icon("skiros"))
        self.setWindowTitle(descriptor.label or descriptor.class_name)
        self.resize(1280, 820)
        self.setDockNestingEnabled(True)
        self._host_settings = store.root().get_settings(f"host__{_tidy(descriptor.plugin_id)}")
        self._build_menu()
        self.main_plugin = self.open_plugin(descriptor, dock=False, argv=argv)
        for entry in read_json(self._host_settings, "docks", []) or []:
            match = [d for d in self.descriptors if isinstance(entry, list) and entry and d.plugin_id == entry[0]]
            if match:
                self.open_plugin(match[0], dock=True, serial=entry[1] if len(entry) > 1 else None)
        geometry = read_str(self._host_settings, "geometry", "")
        state = read_str(self._host_settings, "state", "")
        if geometry:
            self.restoreGeometry(base64.b64decode(geometry))
        if state:
            self.restoreState(base64.b64decode(state))
        self._closed = False

    def _build_menu(self):
        file_menu = self.menuBar().addMenu("&File")
        save = QAction("Save settings", self)
        save.setShortcut("Ctrl+S")
        save.triggered.connect(self.save_settings)
        file_menu.addAction(save)
        quit_action = QAction("Quit", self)
        quit_action.setShortcut("Ctrl+Q")
        quit_action.triggered.connect(self.close)
        file_menu.addAction(quit_action)
        plugins_menu = self.menuBar().addMenu("&Plugins")
        for d in self.descriptors:
            action = QAction(d.label or d.class_name, self)
            action.setToolTip(d.description)
            action.triggered.connect(lambda _checked=False, d=d: self.open_plugin(d, dock=True))
            plugins_menu.addAction(action)
        help_menu = self.menuBar().addMenu("&Help")
        about = QAction("About", self)
        about.triggered.connect(self._about)
        help_menu.addAction(about)

    def _about(self):
        QMessageBox.about(self, "SkiROS2 GUI", "SkiROS2 GUI: rqt plugins for skills, the world model and logs, in "
                          f"a standalone host.\nSettings: {self.store.path}")

    def _next_serial(self, descriptor):
        used = {serial for d, serial, *_ in self.instances if d.plugin_id == descriptor.plugin_id}
        serial = 1
        while serial in used:
            serial += 1
        return serial

    def open_plugin(self, descriptor, dock=True, serial=None, argv=()):
        """Loads a plugin instance (restoring its settings); the main one is the central widget."""
        serial = serial if serial is not None else self._next_serial(descriptor)
        context = HostContext(serial, argv)
        holder = {}
        context.widget_added.connect(lambda w: self._place(w, dock, descriptor, serial, holder))
        plugin = load_plugin_class(descriptor)(context)
        entry = [descriptor, serial, context, plugin, holder.get("dock")]
        self.instances.append(entry)
        context.close_requested.connect(lambda: self._close_instance(entry))
        plugin_settings, instance_settings = self._settings_of(descriptor, serial)
        plugin.restore_settings(plugin_settings, instance_settings)
        return plugin

    def _place(self, widget, dock, descriptor, serial, holder):
        if not dock and self.centralWidget() is None:
            self.setCentralWidget(widget)
            return
        d = QDockWidget(widget.windowTitle() or descriptor.label, self)
        d.setObjectName(f"dock__{_tidy(descriptor.plugin_id)}__{serial}")
        d.setWidget(widget)
        d.setAttribute(Qt.WA_DeleteOnClose, False)
        self.addDockWidget(Qt.RightDockWidgetArea, d)
        holder["dock"] = d
        d.visibilityChanged.connect(lambda visible, d=d: None if visible or self._closed else
                                    self._dock_closed(d))

    def _dock_closed(self, dock):
        for entry in list(self.instances):
            if entry[4] is dock and not dock.isVisible() and not self.isMinimized():
                self._close_instance(entry)

    def _close_instance(self, entry):
        if entry not in self.instances:
            return
        if entry[4] is None:                # the main plugin: closing it closes the window
            self.close()
            return
        self._save_instance(entry)
        entry[3].shutdown_plugin()
        self.instances.remove(entry)
        entry[4].deleteLater()

    def _settings_of(self, descriptor, serial):
        root = self.store.root()
        return (root.get_settings(f"plugin__{_tidy(descriptor.plugin_id)}"),
                root.get_settings(f"plugin__{_tidy(descriptor.plugin_id)}__{serial}"))

    def _save_instance(self, entry):
        descriptor, serial, _context, plugin, _dock = entry
        plugin.save_settings(*self._settings_of(descriptor, serial))

    def save_settings(self):
        """Writes every plugin's settings and the window layout to the settings file."""
        for entry in self.instances:
            self._save_instance(entry)
        self._host_settings.set_value("geometry", base64.b64encode(bytes(self.saveGeometry())).decode())
        self._host_settings.set_value("state", base64.b64encode(bytes(self.saveState())).decode())
        self._host_settings.set_value("docks", [[d.plugin_id, s] for d, s, _c, _p, dock in self.instances
                                                if dock is not None])
        try:
            self.store.save()
        except OSError as exc:
            import skiros2_common.tools.logger as log

            log.error(_TAG, f"Cannot write the settings file {self.store.path}: {exc}")

    def closeEvent(self, event):  # noqa: N802 - Qt's name
        if not self._closed:
            self.save_settings()
            self._closed = True
            for entry in reversed(self.instances):
                entry[3].shutdown_plugin()
            self.instances.clear()
        event.accept()



def build_parser():
    parser = argparse.ArgumentParser(
        prog="skiros_gui", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="The SkiROS2 GUI: skills and tasks, the world model, logs (rqt plugins in a standalone host).",
        epilog=__doc__.split("\n\n", 1)[1])
    parser.add_argument("-s", "--standalone", metavar="NAME", default="Skiros",
                        help="the plugin to open, as for rqt_gui -s (default: Skiros, the combined GUI)")
    parser.add_argument("--list", action="store_true", help="list the plugins and exit")
    parser.add_argument("--settings", metavar="FILE", default=None,
                        help="the settings file (default: ~/.config/skiros2/skiros_gui.json)")
    parser.add_argument("--clear-config", action="store_true", help="start with default settings")
    parser.add_argument("--args", nargs=argparse.REMAINDER, default=[], help="arguments for the plugin")
    return parser


def main(argv=None):
    """Entry point of ``rosrun skiros2_gui skiros_gui``; returns the exit code."""
    argv = list(sys.argv if argv is None else argv)
    ros_free = [a for a in argv[1:] if ":=" not in a]
    args = build_parser().parse_args(ros_free)
    try:
        descriptors = _descriptors()
    except Exception as exc:  # noqa: BLE001 - a broken installation: say so
        print(f"skiros_gui: cannot read the package's plugin.xml: {exc}", file=sys.stderr)
        return 1
    if args.list:
        for d in descriptors:
            print(f"{d.plugin_id:28s} {d.class_type:36s} {d.label}")
        return 0
    try:
        descriptor = find_plugins(descriptors, args.standalone)
    except PluginNotFound as exc:
        print(f"skiros_gui: {exc}", file=sys.stderr)
        return 2
    path = args.settings or default_settings_path()
    try:
        store = JsonSettingsStore(path)
    except SettingsFileError as exc:
        print(f"skiros_gui: {exc}", file=sys.stderr)
        return 2
    if args.clear_config:
        store.clear()

    app = QApplication.instance() or QApplication(argv[:1])
    app.setApplicationName("skiros_gui")
    start_ros_node(argv)
    window = HostWindow(descriptor, store, descriptors, args.args)
    window.show()
    gc.freeze()   # what start-up made (Qt wrappers, modules) leaves the collector's full passes: shorter pauses
    print(f"skiros_gui: {descriptor.label or descriptor.class_name} open (settings: {store.path})", flush=True)
    signal.signal(signal.SIGINT, lambda *_: window.close())
    signal.signal(signal.SIGTERM, lambda *_: window.close())
    keep_python_awake = QTimer()          # lets Python run its signal handlers while Qt waits
    keep_python_awake.timeout.connect(lambda: None)
    keep_python_awake.start(200)
    code = app.exec_()
    clean = _shutdown_ros()
    print(f"skiros_gui: closed; settings saved to {store.path}", flush=True)
    if not clean:
        # rospy is still trying to reach a master that never came: its shutdown would wait for it forever
        sys.stderr.flush()
        os._exit(code)
    return code


def _shutdown_ros(timeout=3.0):
    """Shuts rospy down; False if that did not finish within ``timeout`` seconds."""
    import rospy

    if not rospy.core.is_initialized():
        return True
    done = threading.Event()

    def shutdown():
        rospy.signal_shutdown("GUI closed")
        done.set()

    threading.Thread(target=shutdown, name="skiros_gui-shutdown", daemon=True).start()
    return done.wait(timeout)
