"""The tf frames the spatial reasoner publishes: one pre-built ``TransformStamped`` per published element (and
one more for its ``PushToFrameId`` alias), changed only when the element's pose changes, and sent to tf in ONE
message per cycle. The frames are also kept as a chain (frame -> (base frame, pose)) so that poses between the
reasoner's own frames are computed locally, without a tf lookup.
"""

from __future__ import annotations

from collections.abc import Callable

from skiros2_common.core.geometry import IDENTITY, compose

__all__ = ["FramePublisher"]


class _Frame:
    """A published frame: its pre-built TransformStamped and, if PushToFrameId is set, its alias."""

    __slots__ = ("msg", "push")

    def __init__(self, msg, push=None):
        self.msg = msg
        self.push = push


def _make_transform(parent, child):
    from geometry_msgs.msg import TransformStamped
    msg = TransformStamped()
    msg.header.frame_id = parent
    msg.child_frame_id = child
    msg.transform.rotation.w = 1.0
    return msg


class FramePublisher:
    """The published frames of the elements (not thread-safe: the reasoner's lock guards it).

    Args:
        tf: ``tf()`` -> the tf backend (``publish``, ``now``, optionally ``remember``) or None.
    """

    def __init__(self, tf: Callable):
        self._tf = tf
        self._frames: dict[str, _Frame] = {}   # element id -> _Frame
        self._chain: dict = {}                  # frame id -> (base frame id, pose): our own frames
        self._batch: list = []
        self._batch_dirty = False
        self._last_stamp = None

    def __contains__(self, eid):
        return eid in self._frames

    @property
    def batch(self) -> list:
        """The messages of the last :meth:`publish` (the same objects every cycle while no frame comes or goes)."""
        return self._batch

    def clear(self):
        self._frames.clear()
        self._chain.clear()
        self._batch = []
        self._batch_dirty = True

    def drop(self, eid):
        """Stop publishing the frame of ``eid``."""
        frame = self._frames.pop(eid, None)
        if frame is not None:
            self._chain.pop(frame.msg.child_frame_id, None)
            if frame.push is not None:
                self._chain.pop(frame.push.child_frame_id, None)
            self._batch_dirty = True

    def update(self, eid, pose, base, push_id=""):
        """Create or update the frame ``eid`` at ``pose`` in ``base`` (and its alias ``push_id``, if any)."""
        frame = self._frames.get(eid)
        if frame is None:
            frame = _Frame(_make_transform(base, eid))
            self._frames[eid] = frame
            self._batch_dirty = True
        elif frame.msg.header.frame_id != base:
            self._chain.pop(frame.msg.child_frame_id, None)
            frame.msg.header.frame_id = base
        if push_id:
            if frame.push is None:
                frame.push = _make_transform(base, push_id)
                self._batch_dirty = True
            elif frame.push.child_frame_id != push_id:
                self._chain.pop(frame.push.child_frame_id, None)
                frame.push.child_frame_id = push_id
            frame.push.header.frame_id = base
        elif frame.push is not None:
            self._chain.pop(frame.push.child_frame_id, None)
            frame.push = None
            self._batch_dirty = True
        remember = getattr(self._tf(), "remember", None)
        for msg in (frame.msg, frame.push):
            if msg is None:
                continue
            t, r = msg.transform.translation, msg.transform.rotation
            (t.x, t.y, t.z), (r.x, r.y, r.z, r.w) = pose
            self._chain[msg.child_frame_id] = (msg.header.frame_id, pose)
            if remember is not None:
                remember(msg)       # frames others hang below ours resolve in our own buffer too

    def publish(self):
        """Send every frame in one message, stamped now (nothing when time did not move)."""
        tf = self._tf()
        if tf is None:
            return
        if self._batch_dirty:
            batch = []
            for frame in self._frames.values():
                batch.append(frame.msg)
                if frame.push is not None:
                    batch.append(frame.push)
            self._batch = batch
            self._batch_dirty = False
        if not self._batch:
            return
        stamp = tf.now()
        if stamp == self._last_stamp:
            return          # time did not move (paused simulation): tf2 would drop repeated data
        self._last_stamp = stamp
        for msg in self._batch:
            msg.header.stamp = stamp
        tf.publish(self._batch)

    def root_pose(self, frame):
        """(root, pose of ``frame`` in root) following our own frames up to one we do not publish."""
        pose = IDENTITY
        seen = set()
        while frame in self._chain and frame not in seen:
            seen.add(frame)
            base, p = self._chain[frame]
            pose = compose(p, pose)
            frame = base
        return frame, pose
