"""The Logs tab: the progress stream with include/exclude filters, task logs saved to a folder, and the replay
of a saved task log in a tree (step forward and back through its updates, or play it)."""

from __future__ import annotations

import os
import re
import time

from python_qt_binding.QtCore import Qt, QTimer
from python_qt_binding.QtGui import QFontDatabase
from python_qt_binding.QtWidgets import (
    QCheckBox,
    QFileDialog,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QListWidget,
    QListWidgetItem,
    QPlainTextEdit,
    QPushButton,
    QSlider,
    QSplitter,
    QStyle,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from skiros2_gui.core.log_format import LineFilter, LogFormatError, format_line
from skiros2_gui.core.replay import Replay, TaskLog
from skiros2_gui.core.settings import read_bool, read_str
from skiros2_gui.ros.backend import DEFAULT_LOG_FOLDER

from .graph_view import GraphPanel
from .node_panel import NodePanel
from .task_tree import TaskTreeWidget
from .view import View, filter_box, media_buttons

__all__ = ["LogsView"]

VIEW_LINES = 5000


_LOG_NAME = re.compile(r"^\d{4}-(\d\d-\d\d)_(\d\d)-(\d\d)-(\d\d)_(.+)_task(\d+)_(.*)\.jsonl$")


def _log_title(file_name):
    """``12-16 19:37:54`` and ``test_robot #5 gui_mission`` (two lines) for a task log's file name (the name
    itself otherwise)."""
    m = _LOG_NAME.match(file_name)
    if m is None:
        return file_name
    day, hh, mm, ss, robot, task, skill = m.groups()
    return f"{day} {hh}:{mm}:{ss}\n{robot} #{task}  {skill}"


class LogsView(View):
    """See the module docstring."""

    COMPONENTS = ("ros", "skills")

    def __init__(self, parent=None, handle=None):
        super().__init__(parent, handle)
        self.setObjectName("LogsView")
        self._received = self._skipped = 0
        self._counted_at = time.monotonic()
        self._stale = False
        self._filter = LineFilter()
        self.replay = None
        self._replay_key = None
        self._playing = False
        self._last_path = ""
        self._build()
        self._apply_folder()
        self.listen()

    # --- layout ---------------------------------------------------------------------------------------
    def _build(self):
        row = QHBoxLayout()
        row.addWidget(QLabel("Folder", self))
        self.folder = QLineEdit(os.path.expanduser(DEFAULT_LOG_FOLDER), self)
        self.folder.setToolTip("Task logs are saved here, one file per task")
        self.folder.editingFinished.connect(self._apply_folder)
        row.addWidget(self.folder, 1)
        browse = QPushButton("Browse...", self)
        browse.clicked.connect(self._browse)
        row.addWidget(browse)
        self.save_logs = QCheckBox("Save logs", self)
        self.save_logs.setToolTip("Write every task's progress to its own file in the folder (it can be replayed)")
        self.save_logs.toggled.connect(self._apply_folder)
        row.addWidget(self.save_logs)
        self.counts = QLabel("", self)
        self.counts.setStyleSheet("color:#707070;")
        self.counts.setMinimumWidth(90)
        row.addWidget(self.counts)
        self.body.addLayout(row)

        row = QHBoxLayout()
        row.addWidget(QLabel("Include", self))
        self.include = filter_box(self, "comma-separated words in the label, message or state",
                                  lambda _t: self._filters_changed())
        row.addWidget(self.include, 1)
        row.addWidget(QLabel("Exclude", self))
        self.exclude = filter_box(self, "comma-separated words", lambda _t: self._filters_changed())
        row.addWidget(self.exclude, 1)
        self.freeze = QCheckBox("Hold", self)
        self.freeze.setToolTip("Hold the view still (lines keep being recorded)")
        self.freeze.toggled.connect(lambda on: None if on else self._refilter())
        row.addWidget(self.freeze)
        clear = QPushButton("Clear", self)
        clear.clicked.connect(self.clear)
        row.addWidget(clear)
        self.body.addLayout(row)

        split = QSplitter(Qt.Vertical, self)
        split.setObjectName("logsSplit")
        self.text = QPlainTextEdit(split)
        self.text.setObjectName("logText")
        self.text.setReadOnly(True)
        self.text.setLineWrapMode(QPlainTextEdit.NoWrap)
        self.text.setMaximumBlockCount(VIEW_LINES)
        font = QFontDatabase.systemFont(QFontDatabase.FixedFont)
        font.setPointSizeF(max(font.pointSizeF() - 1, 8))
        self.text.setFont(font)
        self.text.setPlaceholderText("HH:MM:SS;progress_time;parent_label;parent_id;label;id;state;code;message")

        replay_box = QGroupBox("Replay a saved task log", split)
        rl = QHBoxLayout(replay_box)
        files = QWidget(replay_box)
        fl = QVBoxLayout(files)
        fl.setContentsMargins(0, 0, 0, 0)
        self.files = QListWidget(files)
        self.files.setObjectName("savedLogs")
        self.files.setWordWrap(True)
        self.files.setAlternatingRowColors(True)
        self.files.itemActivated.connect(lambda item: self.open_log(item.data(Qt.UserRole)))
        fl.addWidget(self.files, 1)
        buttons = QHBoxLayout()
        refresh = QPushButton("Refresh", files)
        refresh.clicked.connect(self.refresh_files)
        open_button = QPushButton("Open...", files)
        open_button.clicked.connect(self._choose_log)
        buttons.addWidget(refresh)
        buttons.addWidget(open_button)
        fl.addLayout(buttons)
        rl.addWidget(files, 1)

        player = QWidget(replay_box)
        pl = QVBoxLayout(player)
        pl.setContentsMargins(0, 0, 0, 0)
        self.replay_title = QLabel("Open a saved task log to replay it.", player)
        self.replay_title.setWordWrap(True)
        pl.addWidget(self.replay_title)
        (self.first_button, self.back_button, self.play_button, self.forward_button, self.last_button,
         controls) = media_buttons(player, [
            (QStyle.SP_MediaSkipBackward, "", "First update", lambda: self.seek(0)),
            (QStyle.SP_MediaSeekBackward, "", "One update back", self.step_back),
            (QStyle.SP_MediaPlay, "", "Play at the recorded pace", self.toggle_play),
            (QStyle.SP_MediaSeekForward, "", "One update forward", self.step_forward),
            (QStyle.SP_MediaSkipForward, "", "Last update",
             lambda: self.seek(len(self.replay) - 1 if self.replay else 0))])
        self.slider = QSlider(Qt.Horizontal, player)
        self.slider.valueChanged.connect(self._slider_moved)
        controls.addWidget(self.slider, 1)
        self.position = QLabel("", player)
        self.position.setMinimumWidth(150)
        controls.addWidget(self.position)
        pl.addLayout(controls)
        self.replay_tabs = QTabWidget(player)
        self.replay_tree = TaskTreeWidget(self.replay_tabs, newest_first=False)
        self.replay_tree.node_selected.connect(self._replay_node_selected)
        self.replay_tabs.addTab(self.replay_tree, "Tree")
        self.replay_graph = GraphPanel(self.replay_tabs)
        self.replay_graph.message.connect(self.notify)
        self.replay_graph.node_clicked.connect(self._replay_graph_clicked)
        self.replay_tabs.addTab(self.replay_graph, "Graph")
        inner = QSplitter(Qt.Vertical, player)
        inner.addWidget(self.replay_tabs)
        self.replay_node = NodePanel(inner)
        inner.addWidget(self.replay_node)
        inner.setStretchFactor(0, 3)
        inner.setStretchFactor(1, 1)
        inner.setSizes([350, 120])
        pl.addWidget(inner, 1)
        rl.addWidget(player, 4)
        files.setMaximumWidth(260)
        split.setSizes([210, 540])
        self.split = split
        self.body.addWidget(split, 1)
        self._player = QTimer(self)
        self._player.setSingleShot(True)
        self._player.timeout.connect(self._play_step)
        self._update_replay_controls()

    # --- the live log -------------------------------------------------------------------------------
    def on_log(self, data):
        """The newest records of the last 0.1 s (at most LOG_LINES_PER_PUMP: a screen shows a few dozen lines;
        every record is in the task logs). Nothing is drawn while the tab is hidden or held."""
        records, count = data
        self._received += count
        self._skipped += count - len(records)
        if self.freeze.isChecked() or not self.isVisible():
            self._stale = True
            return
        if self._stale:
            self._refilter()
            return
        lines = [format_line(node, wall) for wall, node in records if self._filter.matches(node)]
        if lines:
            self.text.appendPlainText("\n".join(lines))
        self._update_counts()

    def _update_counts(self):
        now = time.monotonic()
        if now - self._counted_at < 1.0:
            return
        rate = self._received / (now - self._counted_at)
        skipped = self._skipped
        self._counted_at, self._received, self._skipped = now, 0, 0
        self.counts.setText(f"{rate:.0f} lines/s" + (f", {skipped} not drawn (in the saved task logs)" if skipped
                                                      else ""))

    def showEvent(self, event):  # noqa: N802 - Qt's name
        super().showEvent(event)
        if self._stale:
            self._refilter()

    def _filters_changed(self):
        self._filter = LineFilter(self.include.text(), self.exclude.text())
        self._refilter()

    def _refilter(self):
        self._stale = False
        lines = []
        for wall, node in reversed(self.backend.recent_log()):
            if self._filter.matches(node):
                lines.append(format_line(node, wall))
                if len(lines) >= VIEW_LINES:
                    break
        lines.reverse()
        self.text.setPlainText("\n".join(lines))
        self.text.moveCursor(self.text.textCursor().End)

    def lines(self):
        """The lines the view shows (tests)."""
        text = self.text.toPlainText()
        return text.split("\n") if text else []

    def clear(self):
        self.backend.clear_log()
        self.text.clear()

    # --- saving -------------------------------------------------------------------------------------
    def _browse(self):
        folder = QFileDialog.getExistingDirectory(self, "Folder of the task logs", self.folder.text())
        if folder:
            self.folder.setText(folder)
            self._apply_folder()

    def _apply_folder(self):
        book = self.backend.logbook
        book.set_folder(self.folder.text().strip() or DEFAULT_LOG_FOLDER)
        if self.save_logs.isChecked() != book.saving:
            book.set_saving(self.save_logs.isChecked())
            if book.saving:
                self.notify("ok", f"Task logs are saved to {book.folder}")
        self.refresh_files()

    def on_notice(self, data):
        super().on_notice(data)
        if "task log" in data[1] and not self.backend.logbook.saving:
            self.save_logs.blockSignals(True)
            self.save_logs.setChecked(False)
            self.save_logs.blockSignals(False)

    def refresh_files(self):
        folder = os.path.expanduser(self.folder.text().strip() or DEFAULT_LOG_FOLDER)
        self.files.clear()
        try:
            entries = [e for e in os.scandir(folder) if e.is_file() and e.name.endswith(".jsonl")]
        except OSError:
            return
        for e in sorted(entries, key=lambda e: e.stat().st_mtime, reverse=True)[:200]:
            item = QListWidgetItem(_log_title(e.name))
            item.setData(Qt.UserRole, e.path)
            item.setToolTip(f"{e.path} ({e.stat().st_size // 1024 + 1} kB)")
            self.files.addItem(item)

    # --- replay -------------------------------------------------------------------------------------
    def _choose_log(self):
        path, _ = QFileDialog.getOpenFileName(self, "Open a task log", self.folder.text(), "Task logs (*.jsonl)")
        if path:
            self.open_log(path)

    def open_log(self, path):
        """Loads a task log (off the GUI thread) and shows its first update."""
        if not path:
            return
        self.replay_title.setText(f"Reading {os.path.basename(path)}...")

        def loaded(log):
            self._stop_play()
            self.replay = Replay(log)
            self._last_path = path
            started = log.header.get("started")
            when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(started)) if started else "?"
            self.replay_title.setText(f"<b>{log.title or 'task'}</b> · task {log.task_id} on {log.robot} · started "
                                      f"{when} · {len(self.replay)} updates")
            self.slider.blockSignals(True)
            self.slider.setRange(0, max(0, len(self.replay) - 1))
            self.slider.blockSignals(False)
            self.seek(0)

        def failed(exc):
            text = str(exc) if isinstance(exc, (LogFormatError, OSError)) else f"{type(exc).__name__}: {exc}"
            self.replay_title.setText("Open a saved task log to replay it.")
            self.notify("error", f"Cannot replay {path}: {text}")

        self.backend.runner.submit(lambda: TaskLog.load(path), loaded, failed, timeout=60.0, lane="files",
                                   what=f"reading {path}")

    def seek(self, position):
        if self.replay is None:
            return
        self.replay.seek(position)
        self._show_replay()

    def step_forward(self):
        if self.replay is not None:
            self.replay.forward()
            self._show_replay()

    def step_back(self):
        if self.replay is not None:
            self.replay.back()
            self._show_replay()

    def _slider_moved(self, value):
        if self.replay is not None and value != self.replay.position:
            self.seek(value)

    def _show_replay(self):
        replay = self.replay
        task = replay.task.copy()
        task.revision = replay.position            # a new revision per position: the tree repaints
        key = task.key
        if self._replay_key is not None and self._replay_key != key:
            self.replay_tree.clear_tasks()
        self._replay_key = key
        self.replay_tree.update_tasks({key: task})
        if self.replay_tree.selected()[0] is None:
            self.replay_tree.select_task(key)
        self.slider.blockSignals(True)
        self.slider.setValue(max(replay.position, 0))
        self.slider.blockSignals(False)
        wall = replay.wall_time
        clock = time.strftime("%H:%M:%S", time.localtime(wall)) + f".{int(wall % 1 * 1000):03d}" if wall else ""
        self.position.setText(f"{replay.position + 1} / {len(replay)}  {clock}")
        sel_key, node = self.replay_tree.selected()
        self.replay_node.show_node(task if sel_key is not None else None, node)
        self._update_replay_controls()
        self._on_replay_shown(task)

    def _on_replay_shown(self, task):
        self.replay_graph.show_task(task)

    def _replay_graph_clicked(self, node_id):
        if self._replay_key is not None:
            root = self.replay.task.root if self.replay is not None else None
            self.replay_tree.select_task(self._replay_key, -1 if root is not None and root.id == node_id else node_id)

    def _replay_node_selected(self, key, node_id):
        if self.replay is not None and key is not None:
            self.replay_node.show_node(self.replay.task, node_id)
            root = self.replay.task.root
            self.replay_graph.view.set_selected(root.id if node_id == -1 and root is not None else node_id)

    def _update_replay_controls(self):
        has = self.replay is not None and len(self.replay) > 0
        at = self.replay.position if has else -1
        self.first_button.setEnabled(has and at > 0)
        self.back_button.setEnabled(has and at > 0)
        self.forward_button.setEnabled(has and at < len(self.replay) - 1)
        self.last_button.setEnabled(has and at < len(self.replay) - 1)
        self.play_button.setEnabled(has)
        self.slider.setEnabled(has)

    def toggle_play(self):
        if self._playing:
            self._stop_play()
        else:
            self._playing = True
            self.play_button.setIcon(self.style().standardIcon(QStyle.SP_MediaPause))
            if self.replay is not None and self.replay.position >= len(self.replay) - 1:
                self.seek(0)
            self._schedule_play()

    def _schedule_play(self):
        replay = self.replay
        if replay is None or replay.position >= len(replay) - 1:
            self._stop_play()
            return
        now_t = replay.log.updates[replay.position][0]
        next_t = replay.log.updates[replay.position + 1][0]
        self._player.start(int(min(max(next_t - now_t, 0.0), 1.0) * 1000))

    def _play_step(self):
        self.step_forward()
        if self._playing:
            self._schedule_play()

    def _stop_play(self):
        self._playing = False
        self._player.stop()
        self.play_button.setIcon(self.style().standardIcon(QStyle.SP_MediaPlay))

    # --- settings -----------------------------------------------------------------------------------
    def save_settings(self, settings):
        settings.set_value("logs_file_name", self.folder.text())
        settings.set_value("save_logs", self.save_logs.isChecked())
        settings.set_value("include_filters", self.include.text())
        settings.set_value("exclude_filters", self.exclude.text())
        settings.set_value("last_replay", self._last_path)

    def restore_settings(self, settings):
        self.folder.setText(read_str(settings, "logs_file_name", self.folder.text()))
        self.include.setText(read_str(settings, "include_filters", ""))
        self.exclude.setText(read_str(settings, "exclude_filters", ""))
        self.save_logs.setChecked(read_bool(settings, "save_logs", False))
        self._apply_folder()
        last = read_str(settings, "last_replay", "")
        if last and os.path.isfile(last):
            self.open_log(last)

    def shutdown(self):
        self._stop_play()
        super().shutdown()

