"""A task drawn as a tree of boxes (QGraphicsScene): state colours, zoom, fit, collapse, export.

Boxes show the node's label, its processor and its progress message; double-click one to collapse or expand
its subtree; the wheel zooms. :meth:`GraphView.export` writes PNG, SVG or Graphviz dot (by extension).
The drawing is updated in place while the task runs; it is rebuilt only when the tree's nodes change.
"""

from __future__ import annotations

import os

from python_qt_binding.QtCore import QPointF, QRectF, QSize, Qt, Signal
from python_qt_binding.QtGui import QBrush, QColor, QFont, QFontMetricsF, QImage, QPainter, QPainterPath, QPen
from python_qt_binding.QtWidgets import (
    QFileDialog,
    QGraphicsPathItem,
    QGraphicsScene,
    QGraphicsSimpleTextItem,
    QGraphicsView,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QVBoxLayout,
    QWidget,
)

from skiros2_gui.core.graph import LOST_COLOURS, STATE_COLOURS, layout_tree, to_dot
from skiros2_gui.core.progress import shown_fields, state_name, time_text

__all__ = ["GraphPanel", "GraphView", "ExportError"]

BOX_MIN_W, BOX_MAX_W, PAD = 132.0, 260.0, 8.0
NODE_ROLE = 0


class ExportError(Exception):
    """The drawing could not be written (the message names the file and why)."""


class _Box:
    __slots__ = ("frame", "label", "info", "message", "badge", "shown", "size")

    def __init__(self):
        self.frame = self.label = self.info = self.message = self.badge = None
        self.shown = None
        self.size = (0.0, 0.0)


class GraphView(QGraphicsView):
    """Draws one TaskProgress. ``node_clicked(node_id)`` when a box is clicked."""

    node_clicked = Signal(int)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("graphView")
        self.setScene(QGraphicsScene(self))
        self.setRenderHints(QPainter.Antialiasing | QPainter.TextAntialiasing)
        self.setDragMode(QGraphicsView.ScrollHandDrag)
        self.setTransformationAnchor(QGraphicsView.AnchorUnderMouse)
        self.setBackgroundBrush(QBrush(QColor("#fbfbfb")))
        self.task = None
        self.collapsed = set()
        self._boxes = {}
        self._edges = []
        self._ids = None
        self._user_zoomed = False
        self._placeholder = None
        self.selected = None
        self._font = QFont(self.font())
        self._bold = QFont(self._font)
        self._bold.setBold(True)
        self._small = QFont(self._font)
        self._small.setPointSizeF(max(self._font.pointSizeF() - 1.5, 7.0))
        self._metrics = QFontMetricsF(self._bold)
        self._small_metrics = QFontMetricsF(self._small)
        self._show_placeholder("No task to draw: select a task.")

    # --- content ------------------------------------------------------------------------------------
    def show_task(self, task):
        """Draws a TaskProgress (None: nothing)."""
        if task is None:
            self.task = None
            self._ids = None
            self._clear()
            self._show_placeholder("No task to draw: select a task.")
            return
        new_task = self.task is None or self.task.key != task.key
        if new_task:
            self.collapsed = set()
            self._user_zoomed = False
        self.task = task
        ids = (tuple(task.nodes), frozenset(self.collapsed))
        if ids != self._ids:
            self._ids = ids
            self._rebuild()
            if not self._user_zoomed:
                self.fit()
        else:
            for nid, box in self._boxes.items():
                self._paint_box(box, task.nodes[nid])

    def set_selected(self, node_id):
        """Outlines the box of a node (None: none)."""
        before, self.selected = self.selected, node_id
        for nid in (before, node_id):
            box = self._boxes.get(nid)
            if box is not None and self.task is not None and nid in self.task.nodes:
                box.shown = None
                self._paint_box(box, self.task.nodes[nid])

    def toggle(self, node_id):
        """Collapses or expands the subtree of a node."""
        if self.task is None or not self.task.children(node_id):
            return
        (self.collapsed.discard if node_id in self.collapsed else self.collapsed.add)(node_id)
        self.show_task(self.task)

    def expand_all(self):
        self.collapsed = set()
        if self.task is not None:
            self.show_task(self.task)

    def visible_ids(self):
        return list(self._boxes)

    def _clear(self):
        self.scene().clear()
        self._boxes = {}
        self._edges = []
        self._placeholder = None

    def _show_placeholder(self, text):
        self._placeholder = self.scene().addSimpleText(text, self._font)
        self._placeholder.setBrush(QBrush(QColor("#8a8a8a")))

    def _box_size(self, node):
        text_w = max(self._metrics.horizontalAdvance(node.label),
                     min(self._small_metrics.horizontalAdvance(node.message), BOX_MAX_W - 2 * PAD),
                     self._small_metrics.horizontalAdvance(self._info_text(node)))
        w = min(max(text_w + 2 * PAD, BOX_MIN_W), BOX_MAX_W)
        h = self._metrics.height() + 2 * self._small_metrics.height() + 2 * PAD
        return w, h

    @staticmethod
    def _info_text(node):
        kind = node.processor if node.processor else "primitive"
        return f"{kind} · {state_name(node.state)} · {time_text(node.progress_time)}"

    def _rebuild(self):
        self._clear()
        task = self.task
        hidden = set()
        for n in task.nodes.values():
            if n.parent_id in self.collapsed or n.parent_id in hidden:
                hidden.add(n.id)
        order = [nid for nid in task.nodes if nid not in hidden]
        parents = {nid: task.nodes[nid].parent_id for nid in order}
        sizes = {nid: self._box_size(task.nodes[nid]) for nid in order}
        positions = layout_tree(order, parents, sizes, collapsed=self.collapsed)
        edge_pen = QPen(QColor("#8c8c8c"), 1.4)
        for nid in order:
            parent = parents[nid]
            if parent in positions:
                (px, py), (pw, ph) = positions[parent], sizes[parent]
                (cx, cy), (cw, _ch) = positions[nid], sizes[nid]
                start, end = QPointF(px + pw / 2, py + ph), QPointF(cx + cw / 2, cy)
                path = QPainterPath(start)
                mid = (start.y() + end.y()) / 2
                path.cubicTo(QPointF(start.x(), mid), QPointF(end.x(), mid), end)
                edge = self.scene().addPath(path, edge_pen)
                edge.setZValue(-1)
                self._edges.append(edge)
        for nid in order:
            box = _Box()
            x, y = positions[nid]
            w, h = sizes[nid]
            box.size = (w, h)
            rect = QPainterPath()
            rect.addRoundedRect(QRectF(0, 0, w, h), 6, 6)
            box.frame = QGraphicsPathItem(rect)
            box.frame.setPos(x, y)
            box.frame.setData(NODE_ROLE, nid)
            box.frame.setToolTip(f"{task.nodes[nid].type} · {task.nodes[nid].label} (node {nid})")
            self.scene().addItem(box.frame)
            box.label = QGraphicsSimpleTextItem(box.frame)
            box.label.setFont(self._bold)
            box.label.setPos(PAD, PAD - 2)
            box.info = QGraphicsSimpleTextItem(box.frame)
            box.info.setFont(self._small)
            box.info.setPos(PAD, PAD - 2 + self._metrics.height())
            box.message = QGraphicsSimpleTextItem(box.frame)
            box.message.setFont(self._small)
            box.message.setPos(PAD, PAD - 2 + self._metrics.height() + self._small_metrics.height())
            if nid in self.collapsed:
                count = self._descendants(nid)
                box.badge = QGraphicsSimpleTextItem(f"+{count}", box.frame)
                box.badge.setFont(self._bold)
                box.badge.setPos(w - PAD - self._metrics.horizontalAdvance(f"+{count}"), PAD - 2)
            self._boxes[nid] = box
            self._paint_box(box, task.nodes[nid])
        self.scene().setSceneRect(self.scene().itemsBoundingRect().adjusted(-20, -20, 20, 20))

    def _descendants(self, nid):
        count, todo = 0, [nid]
        while todo:
            current = todo.pop()
            for child in self.task.children(current):
                count += 1
                todo.append(child.id)
        return count

    def _paint_box(self, box, node):
        lost = self.task.lost and not self.task.ended
        shown = shown_fields(node, lost)
        if shown == box.shown:
            return
        fill, text = LOST_COLOURS if lost else STATE_COLOURS.get(node.state, STATE_COLOURS[4])
        old = box.shown
        if old is None or old[2:4] != shown[2:4]:
            box.frame.setBrush(QBrush(QColor(fill)))
            selected = node.id == self.selected
            box.frame.setPen(QPen(QColor("#2f6fd0"), 3.0) if selected else QPen(QColor(text).lighter(140), 1.2))
            for item in (box.label, box.info, box.message, box.badge):
                if item is not None:
                    item.setBrush(QBrush(QColor(text)))
        box.shown = shown
        # only the texts that changed: each setText repaints its item (most ticks change the time alone)
        w = box.size[0] - 2 * PAD
        if old is None or old[0] != shown[0]:
            box.label.setText(self._metrics.elidedText(node.label, Qt.ElideRight, w))
        if old is None or old[1:3] != shown[1:3] or old[4] != shown[4]:
            box.info.setText(self._small_metrics.elidedText(self._info_text(node), Qt.ElideRight, w))
        if old is None or old[5] != shown[5]:
            box.message.setText(self._small_metrics.elidedText(node.message, Qt.ElideRight, w))

    # --- view ---------------------------------------------------------------------------------------
    def fit(self):
        rect = self.scene().itemsBoundingRect()
        if rect.isEmpty():
            return
        self.resetTransform()
        self.fitInView(rect.adjusted(-10, -10, 10, 10), Qt.KeepAspectRatio)
        if self.transform().m11() > 1.0:              # never blow small trees up
            self.resetTransform()
            self.centerOn(rect.center())

    def zoom(self, factor):
        self._user_zoomed = True
        scale = self.transform().m11() * factor
        if 0.05 <= scale <= 8.0:
            self.scale(factor, factor)

    def zoom_fit(self):
        self._user_zoomed = False
        self.fit()

    def wheelEvent(self, event):  # noqa: N802 - Qt's name
        self.zoom(1.15 if event.angleDelta().y() > 0 else 1 / 1.15)

    def resizeEvent(self, event):  # noqa: N802 - Qt's name
        super().resizeEvent(event)
        if not self._user_zoomed:
            self.fit()

    def _box_at(self, pos):
        item = self.itemAt(pos)
        while item is not None and item.data(NODE_ROLE) is None:
            item = item.parentItem()
        return item.data(NODE_ROLE) if item is not None else None

    def mousePressEvent(self, event):  # noqa: N802 - Qt's name
        nid = self._box_at(event.pos())
        if nid is not None:
            self.node_clicked.emit(int(nid))
        super().mousePressEvent(event)

    def mouseDoubleClickEvent(self, event):  # noqa: N802 - Qt's name
        nid = self._box_at(event.pos())
        if nid is not None:
            self.toggle(int(nid))
        else:
            super().mouseDoubleClickEvent(event)

    # --- export -------------------------------------------------------------------------------------
    def export(self, path):
        """Writes the drawing: ``.png``, ``.svg`` or ``.dot`` (Graphviz).

        Raises:
            ExportError: an unknown extension, nothing to draw, or the file cannot be written.
        """
        if self.task is None:
            raise ExportError("there is no task to export: select a task first")
        ext = os.path.splitext(path)[1].lower()
        rect = self.scene().itemsBoundingRect().adjusted(-16, -16, 16, 16)
        try:
            if ext == ".dot":
                with open(path, "w", encoding="utf-8") as f:
                    f.write(to_dot(self.task, self.collapsed, name=self.task.title))
            elif ext == ".png":
                scale = 2.0
                image = QImage(QSize(int(rect.width() * scale), int(rect.height() * scale)), QImage.Format_ARGB32)
                image.fill(QColor("white"))
                painter = QPainter(image)
                painter.setRenderHints(QPainter.Antialiasing | QPainter.TextAntialiasing)
                self.scene().render(painter, QRectF(image.rect()), rect)
                painter.end()
                if not image.save(path, "PNG"):
                    raise OSError("Qt could not write the image")
            elif ext == ".svg":
                from python_qt_binding.QtSvg import QSvgGenerator

                generator = QSvgGenerator()
                generator.setFileName(path)
                generator.setSize(QSize(int(rect.width()), int(rect.height())))
                generator.setViewBox(QRectF(0, 0, rect.width(), rect.height()))
                generator.setTitle(self.task.title)
                painter = QPainter(generator)
                self.scene().render(painter, QRectF(0, 0, rect.width(), rect.height()), rect)
                painter.end()
                if not os.path.isfile(path):
                    raise OSError("Qt could not write the SVG file")
            else:
                raise ExportError(f"cannot export to '{ext or path}': use .png, .svg or .dot")
        except OSError as exc:
            raise ExportError(f"cannot write {path}: {exc}") from None
        return path


class GraphPanel(QWidget):
    """A GraphView with zoom, fit, expand-all and export buttons; ``messages(level, text)`` for the outcome."""

    node_clicked = Signal(int)
    message = Signal(str, str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.view = GraphView(self)
        self.view.node_clicked.connect(self.node_clicked)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        bar = QHBoxLayout()
        for text, tip, slot in (("+", "Zoom in (wheel)", lambda: self.view.zoom(1.25)),
                                ("\u2212", "Zoom out (wheel)", lambda: self.view.zoom(0.8)),
                                ("Fit", "Fit the tree into the view", self.view.zoom_fit),
                                ("Expand all", "Expand the collapsed subtrees (double-click a box to collapse it)",
                                 self.view.expand_all),
                                ("Export...", "Save the drawing as PNG, SVG or Graphviz dot", self.export_dialog)):
            b = QPushButton(text, self)
            b.setToolTip(tip)
            b.clicked.connect(slot)
            if len(text) == 1:
                b.setMaximumWidth(32)
            bar.addWidget(b)
        hint = QLabel("double-click a box to collapse it", self)
        hint.setStyleSheet("color:#8a8a8a;")
        bar.addStretch(1)
        bar.addWidget(hint)
        layout.addLayout(bar)
        layout.addWidget(self.view, 1)
        self._folder = os.path.expanduser("~")

    def show_task(self, task):
        self.view.show_task(task)

    def export_dialog(self):
        if self.view.task is None:
            self.message.emit("error", "There is no task to export: select a task first.")
            return
        name = "".join(c if c.isalnum() or c in "-_." else "_" for c in self.view.task.title)[:60] or "task"
        path, chosen = QFileDialog.getSaveFileName(self, "Export the task drawing",
                                                   os.path.join(self._folder, name + ".png"),
                                                   "PNG image (*.png);;SVG drawing (*.svg);;Graphviz dot (*.dot)")
        if not path:
            return
        if not os.path.splitext(path)[1]:
            path += {"SVG": ".svg", "Graphviz": ".dot"}.get(chosen.split()[0], ".png")
        self._folder = os.path.dirname(path)
        self.export(path)

    def export(self, path):
        try:
            self.view.export(path)
        except ExportError as exc:
            self.message.emit("error", f"Export failed: {exc}")
            return False
        self.message.emit("ok", f"Exported the drawing to {path}")
        return True
