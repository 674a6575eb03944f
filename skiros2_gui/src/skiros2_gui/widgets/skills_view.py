"""The Task tab: pick a skill of any robot, fill in what matters, run it, watch and control its task.

Commands go to the skill manager that owns the selected skill (two robots with a skill of the same name are
two entries). Run starts the selected skill as a new task; Tick once, Pause/Resume and Stop act on the task
selected in the task tree (or the last task started here). Their shortcuts (F5 or Ctrl+Return, F10, F6,
Shift+F5) act only while the focus is in this view. Every command is a call off the GUI thread; the task
tree shows what the managers publish, merged to the screen's rate, for any number of tasks and robots.
"""

from __future__ import annotations

import json

from python_qt_binding.QtCore import Qt
from python_qt_binding.QtGui import QKeySequence
from python_qt_binding.QtWidgets import (
    QCheckBox,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QShortcut,
    QSplitter,
    QStyle,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from skiros2_gui.core.settings import read_bool, read_json
from skiros2_gui.core.skill_catalog import RecentSkills, short_name

from .graph_view import GraphPanel
from .node_panel import NodePanel
from .param_editor import ParamTable
from .skill_tree import SkillTreeWidget
from .task_tree import TaskTreeWidget
from .view import View, filter_box, media_buttons

__all__ = ["SkillsView"]

SHORTCUTS = {"run": ("F5", "Ctrl+Return"), "tick": ("F10",), "pause": ("F6",), "stop": ("Shift+F5",)}


class SkillsView(View):
    """See the module docstring."""

    COMPONENTS = ("ros", "skills", "wm")

    def __init__(self, parent=None, handle=None):
        super().__init__(parent, handle)
        self.setObjectName("SkillsView")
        self.agents = {}
        self.skill_classes = {}
        self.recent = RecentSkills()
        self.tick_rates = {}
        self._generation = 0
        self._select_when_seen = None
        self._last_started = None
        self._build()
        self.listen()

    # --- layout ---------------------------------------------------------------------------------------
    def _build(self):
        split = QSplitter(Qt.Horizontal, self)
        split.setObjectName("taskSplit")
        left = QSplitter(Qt.Vertical, split)
        tree_box = QWidget(left)
        tl = QVBoxLayout(tree_box)
        tl.setContentsMargins(0, 0, 0, 0)
        self.filter = filter_box(tree_box, "Filter skills (name, type, category, robot)",
                                 lambda t: self.skill_tree.set_filter(t))
        tl.addWidget(self.filter)
        self.skill_tree = SkillTreeWidget(tree_box)
        self.skill_tree.skill_selected.connect(self._on_skill_selected)
        tl.addWidget(self.skill_tree, 1)

        skill_box = QGroupBox("Skill", left)
        sl = QVBoxLayout(skill_box)
        head = QHBoxLayout()
        self.skill_title = QLabel("Select a skill.", skill_box)
        self.skill_title.setWordWrap(True)
        head.addWidget(self.skill_title, 1)
        self.advanced = QCheckBox("Advanced", skill_box)
        self.advanced.setToolTip("Show the optional parameters too")
        self.advanced.toggled.connect(self._on_advanced)
        head.addWidget(self.advanced)
        sl.addLayout(head)
        self.params = ParamTable(skill_box)
        self.params.elements_wanted.connect(self._want_elements)
        sl.addWidget(self.params, 1)
        self.params_hint = QLabel("", skill_box)
        self.params_hint.setStyleSheet("color:#707070;")
        self.params_hint.setWordWrap(True)
        sl.addWidget(self.params_hint)
        tips = {"run": "Start the selected skill as a new task on its robot",
                "tick": "One tick of the selected task (it stays paused); with no task selected, start the skill "
                        "paused after its first tick",
                "pause": "Pause or resume the selected task", "stop": "Stop (preempt) the selected task"}
        specs = [(QStyle.SP_MediaPlay, "Run", "run", self.run), (QStyle.SP_MediaSkipForward, "Tick once", "tick",
                                                                self.tick_once),
                 (QStyle.SP_MediaPause, "Pause", "pause", self.pause), (QStyle.SP_MediaStop, "Stop", "stop", self.stop)]
        *made, buttons = media_buttons(skill_box, [(icon, text, f"{tips[name]} ({' or '.join(SHORTCUTS[name])})", slot)
                                                   for icon, text, name, slot in specs])
        self.run_button, self.tick_button, self.pause_button, self.stop_button = made
        for _icon, _text, name, slot in specs:
            for keys in SHORTCUTS[name]:
                shortcut = QShortcut(QKeySequence(keys), self, context=Qt.WidgetWithChildrenShortcut)
                shortcut.activated.connect(slot)
        sl.addLayout(buttons)
        left.setStretchFactor(0, 1)
        left.setStretchFactor(1, 1)

        right = QSplitter(Qt.Vertical, split)
        self.task_tabs = QTabWidget(right)
        tasks_page = QWidget(self.task_tabs)
        tp = QVBoxLayout(tasks_page)
        tp.setContentsMargins(0, 0, 0, 0)
        self.task_tree = TaskTreeWidget(tasks_page)
        self.task_tree.node_selected.connect(self._on_node_selected)
        tp.addWidget(self.task_tree, 1)
        task_tools = QHBoxLayout()
        self.debug = QCheckBox("Show running parameters", tasks_page)
        self.debug.setToolTip("The managers send every node's parameters with the progress (the blackboard values)")
        self.debug.toggled.connect(self.backend.set_debug)
        task_tools.addWidget(self.debug)
        task_tools.addStretch(1)
        self.tick_rate_label = QLabel("No robot connected.", tasks_page)
        self.tick_rate_label.setStyleSheet("color:#505050;")
        task_tools.addWidget(self.tick_rate_label)
        self.clear_button = QPushButton("Clear finished", tasks_page)
        self.clear_button.clicked.connect(self.clear_finished)
        task_tools.addWidget(self.clear_button)
        tp.addLayout(task_tools)
        self.task_tabs.addTab(tasks_page, "Tasks")
        self.graph = GraphPanel(self.task_tabs)
        self.graph.node_clicked.connect(self._graph_node_clicked)
        self.graph.message.connect(self.notify)
        self.task_tabs.addTab(self.graph, "Graph")
        self.node_panel = NodePanel(right)
        right.setStretchFactor(0, 3)
        right.setStretchFactor(1, 2)
        split.setStretchFactor(0, 2)
        split.setStretchFactor(1, 3)
        split.setSizes([430, 770])
        self.split, self.left_split, self.right_split = split, left, right
        self.body.addWidget(split, 1)
        self._update_buttons()

    # --- backend events -------------------------------------------------------------------------------
    def on_agents(self, agents):
        self.agents = agents
        self._refresh_skill_tree()

    def on_skill_classes(self, parents):
        self.skill_classes = parents
        self._refresh_skill_tree()

    def _refresh_skill_tree(self):
        skills = {m: {label: h.type for label, h in s.items()} for m, s in self.agents.items()}
        self.skill_tree.set_skills(skills, self.skill_classes, list(self.recent))
        if self._restore_skill is not None and self.skill_tree.select(*self._restore_skill):
            self._restore_skill = None
        self._update_tick_rates()

    _restore_skill = None

    def on_tick_rates(self, rates):
        self.tick_rates = rates
        self._update_tick_rates()

    def _update_tick_rates(self):
        if not self.agents:
            self.tick_rate_label.setText("No robot connected.")
            return
        parts = []
        for name in sorted(self.agents):
            rate = self.tick_rates.get(name, 0.0)
            parts.append(f"{name.strip('/')}: {rate:.1f} Hz" if rate > 0 else f"{name.strip('/')}: idle")
        self.tick_rate_label.setText("   ".join(parts))

    def on_progress(self, data):
        changed, removed = data
        self.task_tree.update_tasks(changed, removed)
        if self._select_when_seen is not None and self.task_tree.select_task(self._select_when_seen):
            self._select_when_seen = None
        key, node = self.task_tree.selected()
        if key is not None and key in changed:
            self.node_panel.show_node(self.task_tree.task(key), node)
        self._update_graph(changed)
        self._update_buttons()

    def _graph_key(self):
        """The task the graph draws: the selected one, else the newest."""
        key, _node = self.task_tree.selected()
        if key is None:
            keys = self.task_tree.task_keys()
            key = keys[-1] if keys else None
        return key

    def _update_graph(self, changed=None):
        key = self._graph_key()
        if changed is None or key in changed or (self.graph.view.task is None) != (key is None) or (
                self.graph.view.task is not None and self.graph.view.task.key != key):
            self.graph.show_task(self.task_tree.task(key) if key is not None else None)

    def _graph_node_clicked(self, node_id):
        key = self.graph.view.task.key if self.graph.view.task is not None else None
        if key is not None:
            root = self.graph.view.task.root
            self.task_tree.select_task(key, -1 if root is not None and root.id == node_id else node_id)

    # --- skill selection ------------------------------------------------------------------------------
    def selected_skill(self):
        return self.skill_tree.selected()

    def _holder(self, manager, label):
        holder = self.agents.get(manager, {}).get(label)
        return holder.copy() if holder is not None else None

    def _on_skill_selected(self, manager, label):
        self._generation += 1
        holder = self._holder(manager, label) if manager else None
        if holder is None:
            self.skill_title.setText("Select a skill." if self.agents else
                                     "No skill manager known yet: start one (roslaunch skiros2 skiros.launch).")
            self.params.set_skill(None)
        else:
            self.skill_title.setText(f"<b>{label}</b> on {manager.strip('/')} · {short_name(holder.type)}")
            self.params.set_skill(holder, self.advanced.isChecked())
        hidden = 0 if holder is None else sum(1 for k, p in holder.ph.items()
                                              if k not in self.params.keys() and k != "Robot")
        self.params_hint.setText(f"{hidden} optional parameter(s) hidden: tick Advanced to set them." if hidden else
                                 ("No parameter to fill in." if holder is not None and not self.params.keys() else ""))
        self._update_buttons()

    def _on_advanced(self, _checked):
        self._on_skill_selected(*self.selected_skill())

    def _want_elements(self, key, template):
        generation = self._generation

        def fill(elements):
            if generation == self._generation:
                self.params.set_candidates(key, elements)

        def failed(exc):
            if generation == self._generation:
                self.params.set_candidates(key, [])
                self.notify("error", f"Cannot list the elements for {key}: {exc}")

        self.backend.wm_call(lambda w: w.resolve_elements(template), fill, failed,
                             what=f"the elements matching {template.type}", key=f"elements:{key}")

    # --- commands -------------------------------------------------------------------------------------
    def _target_task(self):
        """The task the task buttons act on: the selected one, else the last one started here while it runs."""
        key, _node = self.task_tree.selected()
        if key is not None:
            return key
        if self._last_started is not None:
            task = self.task_tree.task(self._last_started)
            if task is not None and not task.ended and not task.lost:
                return self._last_started
        return None

    def _skill_to_run(self):
        manager, label = self.selected_skill()
        if not manager:
            if not self.agents:
                self.notify("error", "No skill manager is running yet: start one (roslaunch skiros2 skiros.launch) "
                                     "and select a skill.")
            else:
                self.notify("error", "Select a skill first.")
            return None
        try:
            return manager, self.params.collect()
        except ValueError as exc:
            self.notify("error", f"{label}: {exc}")
            return None

    def run(self):
        """Starts the selected skill as a new task on its robot."""
        self._start(tick_once=False)

    def _start(self, tick_once):
        choice = self._skill_to_run()
        if choice is None:
            return
        manager, holder = choice

        def started(tid, manager=manager, label=holder.name):
            key = (manager, tid)
            self._last_started = key
            self.recent.used(manager, label)
            self._refresh_skill_tree()
            if tick_once:
                self.task_tree.set_paused(key, True)
            if not self.task_tree.select_task(key):
                self._select_when_seen = key
            self.notify("ok", f"Started {label} on {manager.strip('/')} (task {tid})")

        self.backend.start_skill(manager, holder, started, self.call_failed(f"Starting {holder.name}"),
                                 tick_once=tick_once)

    def tick_once(self):
        key = self._target_task()
        if key is None:
            self._start(tick_once=True)
            return
        self._task_command(key, "tick_once", lambda _tid: self.task_tree.set_paused(key, True))

    def _task_or_say(self, verb):
        key = self._target_task()
        if key is None:
            self.notify("error", f"Select a task to {verb} (or start one with Run).")
        return key

    def pause(self):
        key = self._task_or_say("pause or resume")
        if key is None:
            return
        if self.task_tree.is_paused(key):
            self._task_command(key, "resume", lambda _tid: self.task_tree.set_paused(key, False))
        else:
            self._task_command(key, "pause", lambda _tid: self.task_tree.set_paused(key, True))

    def stop(self):
        key = self._task_or_say("stop")
        if key is None:
            return
        self._task_command(key, "preempt", lambda _tid: self.task_tree.set_paused(key, False))

    def _task_command(self, key, action, done):
        manager, tid = key
        task = self.task_tree.task(key)
        if task is not None and task.ended:
            self.notify("error", f"Task {tid} on {manager.strip('/')} has ended already.")
            return
        if task is not None and task.lost:
            self.notify("error", f"The manager {manager} of task {tid} is gone: the task cannot be controlled.")
            return

        def ok(result):
            done(result)
            self.notify("ok", f"{action.replace('_', ' ').capitalize()}: task {tid} on {manager.strip('/')}")
            self._update_buttons()

        self.backend.task_command(manager, action, tid, ok, self.call_failed(f"{action.replace('_', ' ')} task {tid}"))

    def clear_finished(self):
        self.backend.merger.clear_finished()

    def _on_node_selected(self, key, node_id):
        task = self.task_tree.task(key) if key is not None else None
        self.node_panel.show_node(task, node_id)
        self._update_graph()
        root = task.root if task is not None else None
        self.graph.view.set_selected(root.id if node_id == -1 and root is not None else node_id)
        self._update_buttons()

    def _update_buttons(self):
        key = self._target_task()
        task = self.task_tree.task(key) if key is not None else None
        live = task is not None and not task.ended and not task.lost
        self.pause_button.setText("Resume" if live and self.task_tree.is_paused(key) else "Pause")
        self.pause_button.setEnabled(live)
        self.stop_button.setEnabled(live)
        self.run_button.setEnabled(bool(self.selected_skill()[0]))

    # --- settings -------------------------------------------------------------------------------------
    def save_settings(self, settings):
        settings.set_value("recent", json.dumps(self.recent.to_list()))      # JSON text: rqt keeps INI files
        settings.set_value("last_executed_skill", json.dumps(list(self.selected_skill())))
        settings.set_value("skill_info", self.advanced.isChecked())
        settings.set_value("debug_info", self.debug.isChecked())
        settings.set_value("splitters", json.dumps([[int(s) for s in w.sizes()] for w in
                                                    (self.split, self.left_split, self.right_split)]))

    def restore_settings(self, settings):
        self.recent = RecentSkills(read_json(settings, "recent", []) or [])
        self.advanced.setChecked(read_bool(settings, "skill_info", False))
        self.debug.setChecked(read_bool(settings, "debug_info", False))
        last = read_json(settings, "last_executed_skill", None)
        if isinstance(last, list) and len(last) == 2 and all(isinstance(x, str) for x in last) and last[0]:
            self._restore_skill = tuple(last)
        sizes = read_json(settings, "splitters", None)
        if isinstance(sizes, list) and len(sizes) == 3:
            for widget, s in zip((self.split, self.left_split, self.right_split), sizes, strict=True):
                if isinstance(s, list) and all(isinstance(x, int) for x in s):
                    widget.setSizes(s)
        self._refresh_skill_tree()
