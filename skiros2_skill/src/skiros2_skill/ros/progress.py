"""The ``~monitor`` progress of a task: one ``skiros2_msgs/TreeProgress`` with a SkillProgress per tree node.

Two ways to the same bytes on the wire:

- :func:`tree_progress` builds the genpy message (used when the parameters are wanted: ``~set_debug``);
- :class:`ProgressEncoder` writes the serialized message directly. It keeps, per node, the bytes of the fields
  that rarely change (robot, ids, parent, type, label, processor) and packs only state, code, times and message
  at each tick: a third to a fifth of the cost of building and serializing genpy messages, which matters at 20
  tasks x 30 nodes x 25 Hz. :class:`RawTreeProgress` carries those bytes through ``rospy.Publisher.publish``.

Both read the tree through ``Task.snapshot()`` (root first, parents before children). :class:`ProgressPublisher`
publishes them for a skill manager: ``~monitor`` after each tick of a task, ``~tick_rate`` after each tick loop,
and ``~set_debug`` switches the parameters into the messages.
"""

from __future__ import annotations

import struct

import skiros2_common.ros.utils as utils
import skiros2_common.tools.logger as log
import skiros2_msgs.msg as msgs

__all__ = ["ProgressEncoder", "ProgressPublisher", "RawTreeProgress", "i16", "snapshot_to_msg", "tree_progress"]

_TAG = "SkillManager"

_U32 = struct.Struct("<I")
_I16X2 = struct.Struct("<hh")
_I16 = struct.Struct("<h")
_DYNAMIC = struct.Struct("<hhff")
_CACHE_LIMIT = 20000


def i16(x):
    """Fits an int into the int16 fields of the progress messages (values beyond the range wrap around)."""
    x = int(x)
    if -32768 <= x <= 32767:
        return x
    return (x + 32768) % 65536 - 32768


def _string(text):
    data = text.encode("utf-8")
    return _U32.pack(len(data)) + data


def snapshot_to_msg(snapshot, robot):
    """The genpy TreeProgress of a ``Task.snapshot()`` (its ``params``, when taken, serialized as JSON, §4.2)."""
    entries = []
    for d in snapshot:
        params = utils.serializeParamMap(d["params"]) if d["params"] else []
        entries.append(msgs.SkillProgress(
            robot, i16(d["task_id"]), i16(d["id"]), d["parent_label"], i16(d["parent_id"]), d["type"], d["label"],
            params, d["processor"], d["state"], i16(d["progress_code"]), d["progress_period"], d["progress_time"],
            d["progress_message"]))
    return msgs.TreeProgress(progress=entries)


def tree_progress(task, robot, with_params=False):
    """The genpy TreeProgress of a task (``with_params``: every node's parameters)."""
    return snapshot_to_msg(task.snapshot(with_params=with_params), robot)


class RawTreeProgress(msgs.TreeProgress):
    """A TreeProgress whose serialized form is given (``payload``); ``progress`` stays empty in this process."""

    __slots__ = ["payload"]

    def __init__(self, payload=b""):
        super().__init__()
        self.payload = payload

    def serialize(self, buff):
        buff.write(self.payload)


class ProgressEncoder:
    """Serializes the TreeProgress of a task, reusing the bytes of each node's constant fields.

    Args:
        robot: the ``robot`` field (the manager's node name).
    """

    def __init__(self, robot):
        self._robot = _string(robot)
        self._prefixes = {}  # (task, node, parent ids, parent label, type, label, processor) -> their bytes

    def encode(self, task):
        """The serialized TreeProgress of ``task`` (bytes)."""
        return self.encode_snapshot(task.snapshot())

    def encode_snapshot(self, snapshot):
        """The serialized TreeProgress of a ``Task.snapshot()`` without params (bytes)."""
        prefixes = self._prefixes
        if len(prefixes) > _CACHE_LIMIT:
            prefixes.clear()
        parts = []
        append = parts.append
        pack = _DYNAMIC.pack
        u32 = _U32.pack
        for d in snapshot:
            key = (d["task_id"], d["id"], d["parent_id"], d["parent_label"], d["type"], d["label"], d["processor"])
            cached = prefixes.get(key)
            if cached is None:
                tid, nid, pid, plabel, ntype, label, processor = key
                cached = prefixes[key] = b"".join((
                    self._robot, _I16X2.pack(i16(tid), i16(nid)), _string(plabel), _I16.pack(i16(pid)),
                    _string(ntype), _string(label), _U32.pack(0), _string(processor)))
            append(cached)
            code = d["progress_code"]
            append(pack(d["state"], code if -32768 <= code <= 32767 else i16(code), d["progress_period"],
                        d["progress_time"]))
            text = d["progress_message"].encode("utf-8")
            append(u32(len(text)))
            append(text)
        return u32(len(snapshot)) + b"".join(parts)

    def message(self, task):
        """A RawTreeProgress of ``task`` to publish."""
        return RawTreeProgress(self.encode(task))


class ProgressPublisher:
    """The progress topics of a skill manager node: ``~monitor`` (TreeProgress of one task, after each of its
    ticks; nothing is encoded while nobody listens), ``~tick_rate`` (std_msgs/Empty after each tick loop) and
    ``~set_debug`` (std_msgs/Bool: true puts every node's parameters into the progress).

    Args:
        manager: the SkillManager whose tasks it publishes (it observes their progress and the tick loops).
        name: the node name (the ``robot`` field of the messages).
    """

    def __init__(self, manager, name):
        import rospy
        from std_msgs.msg import Bool, Empty

        self._rospy = rospy
        self._name = name
        self._debug = False
        self._encoder = ProgressEncoder(name)
        self._monitor_pub = rospy.Publisher("~monitor", msgs.TreeProgress, queue_size=20)
        self._tick_pub = rospy.Publisher("~tick_rate", Empty, queue_size=20)
        self._empty = Empty()
        self._debug_sub = rospy.Subscriber("~set_debug", Bool, self._on_set_debug)
        manager.observe_task_progress(self.publish_progress)
        manager.observe_tick(self.publish_tick)

    @property
    def debug(self):
        """True while the progress carries every node's parameters (``~set_debug``)."""
        return self._debug

    def _on_set_debug(self, msg):
        debug, changed = bool(msg.data), bool(msg.data) != self._debug
        self._debug = debug   # before the log line: who reads it may rely on the new mode
        if changed:
            log.info(_TAG, "debug on: progress messages carry the parameters of every node" if debug else
                     "debug off")

    def publish_tick(self):
        """One ``~tick_rate`` message (a tick loop is over)."""
        try:
            self._tick_pub.publish(self._empty)
        except self._rospy.ROSException:
            pass

    def publish_progress(self, task):
        """The ``~monitor`` message of ``task``, when somebody listens."""
        pub = self._monitor_pub
        if pub.get_num_connections() == 0:
            return
        try:
            if self._debug:
                pub.publish(tree_progress(task, self._name, with_params=True))
            else:
                pub.publish(self._encoder.message(task))
        except self._rospy.ROSException:
            pass
