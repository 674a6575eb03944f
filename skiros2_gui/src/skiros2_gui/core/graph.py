"""A task tree as a drawing: the layout of its boxes and its Graphviz ``dot`` text.

:func:`layout_tree` places boxes of given sizes top-down: each parent centred above its children,
subtrees side by side without overlap, collapsed nodes drawn without their subtree. :func:`to_dot`
writes the same tree, with the state colours of the views, for Graphviz (``dot -Tpdf task.dot``).
"""

from __future__ import annotations

__all__ = ["STATE_COLOURS", "layout_tree", "to_dot", "visible_children"]

STATE_COLOURS = {          # fill, text; the views use the same (success green, failure red, running amber, idle grey)
    1: ("#b9e3b2", "#1f4d1a"),
    2: ("#f3b3ae", "#6b1410"),
    3: ("#ffd98a", "#5c4000"),
    4: ("#dedede", "#404040"),
}
LOST_COLOURS = ("#ececec", "#8a8a8a")


def visible_children(children, node_id, collapsed):
    return [] if node_id in collapsed else children.get(node_id, [])


def layout_tree(order, parents, sizes, collapsed=(), h_gap=18.0, v_gap=46.0):
    """Positions of the boxes of a tree.

    Args:
        order: node ids, parents before children (children keep this order).
        parents: {id: parent id} (-1 or None for roots).
        sizes: {id: (width, height)}.
        collapsed: ids whose subtrees are hidden.

    Returns:
        {id: (x, y)}: the top-left corner of each visible box (hidden nodes are absent).
    """
    children = {}
    roots = []
    for nid in order:
        parent = parents.get(nid)
        if parent in (None, -1) or parent not in parents:
            roots.append(nid)
        else:
            children.setdefault(parent, []).append(nid)
    collapsed = set(collapsed)
    widths = {}

    def subtree_width(nid):
        kids = visible_children(children, nid, collapsed)
        own = sizes[nid][0]
        if not kids:
            widths[nid] = own
        else:
            total = sum(subtree_width(k) for k in kids) + h_gap * (len(kids) - 1)
            widths[nid] = max(own, total)
        return widths[nid]

    row_heights = {}

    def depth_heights(nid, depth):
        row_heights[depth] = max(row_heights.get(depth, 0.0), sizes[nid][1])
        for k in visible_children(children, nid, collapsed):
            depth_heights(k, depth + 1)

    for r in roots:
        subtree_width(r)
        depth_heights(r, 0)
    row_y = {}
    y = 0.0
    for depth in sorted(row_heights):
        row_y[depth] = y
        y += row_heights[depth] + v_gap

    positions = {}

    def place(nid, left, depth):
        kids = visible_children(children, nid, collapsed)
        w, h = sizes[nid]
        if kids:
            total = sum(widths[k] for k in kids) + h_gap * (len(kids) - 1)
            x = left + (widths[nid] - total) / 2.0
            for k in kids:
                place(k, x, depth + 1)
                x += widths[k] + h_gap
            first, last = positions[kids[0]], positions[kids[-1]]
            centre = (first[0] + sizes[kids[0]][0] / 2.0 + last[0] + sizes[kids[-1]][0] / 2.0) / 2.0
        else:
            centre = left + widths[nid] / 2.0
        positions[nid] = (centre - w / 2.0, row_y[depth] + (row_heights[depth] - h) / 2.0)

    left = 0.0
    for r in roots:
        place(r, left, 0)
        left += widths[r] + h_gap * 2
    return positions


def _dot_text(text):
    return text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")


def to_dot(task, collapsed=(), name="task"):
    """Graphviz text of a TaskProgress (collapsed subtrees left out, their roots marked ``...``)."""
    collapsed = set(collapsed)
    lines = [f'digraph "{_dot_text(name)}" {{', "  rankdir=TB;",
             '  node [shape=box, style="rounded,filled", fontname="DejaVu Sans", fontsize=10];',
             "  edge [arrowhead=none, color=\"#808080\"];"]
    hidden = set()
    for n in task.nodes.values():
        if n.parent_id in collapsed or n.parent_id in hidden:
            hidden.add(n.id)
    for n in task.nodes.values():
        if n.id in hidden:
            continue
        fill, text = LOST_COLOURS if task.lost and not task.ended else STATE_COLOURS.get(n.state, STATE_COLOURS[4])
        label = n.label if not n.processor else f"{n.label}\n{n.processor}"
        if n.message:
            label += f"\n{n.message[:60]}"
        if n.id in collapsed and task.children(n.id):
            label += "\n..."
        lines.append(f'  n{n.id} [label="{_dot_text(label)}", fillcolor="{fill}", fontcolor="{text}"];')
    for n in task.nodes.values():
        if n.id not in hidden and n.parent_id in task.nodes and n.parent_id not in hidden:
            lines.append(f"  n{n.parent_id} -> n{n.id};")
    lines.append("}")
    return "\n".join(lines) + "\n"
