"""The ``~monitor`` progress of a task: one ``skiros2_msgs/TreeProgress`` with a SkillProgress per tree node.

Two ways to the same bytes on the wire:

- :func:`tree_progress` builds the genpy message (used when the parameters are wanted: ``~set_debug``);
- :class:`ProgressEncoder` writes the serialized message directly. It keeps, per node, the bytes of the fields
  that rarely change (robot, ids, parent, type, label, processor) and packs only state, code, times and message
  at each tick: a third to a fifth of the cost of building and serializing genpy messages, which matters at 20
  tasks x 30 nodes x 25 Hz. :class:`RawTreeProgress` carries those bytes through ``rospy.Publisher.publish``.

On the receiving side, :class:`DecodedTreeProgress` is the message class a ``~monitor`` subscriber gives rospy
(same ``_type`` and ``_md5sum``): its ``deserialize`` (:class:`ProgressDecoder`) decodes each node's constant fields
once, keyed by their bytes, and per message only state, code, times and message, building the SkillProgress and
Param instances without genpy's generic ``__init__``: half the time of genpy's own. Callbacks get a plain
TreeProgress, equal to the one genpy would have decoded.

Both read the tree through ``Task.snapshot()`` (root first, parents before children). :class:`ProgressPublisher`
publishes them for a skill manager: ``~monitor`` after each tick of a task, ``~tick_rate`` after each tick loop,
and ``~set_debug`` switches the parameters into the messages.
"""

from __future__ import annotations

import codecs
import struct

import genpy

import skiros2_common.ros.utils as utils
import skiros2_common.tools.logger as log
import skiros2_msgs.msg as msgs

__all__ = ["DecodedTreeProgress", "ProgressDecoder", "ProgressEncoder", "ProgressPublisher", "RawTreeProgress", "i16",
           "snapshot_to_msg", "tree_progress"]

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


class ProgressDecoder:
    """Decodes serialized TreeProgress messages into SkillProgress lists, caching each node's constant part.

    The constant part of a node (robot, task_id, id, parent_label, parent_id, type, label, params, processor) is
    located by its length fields, and decoded only the first time its bytes are seen; ``limit`` bounds the cache
    (it is emptied when full). Thread-safe (a lost race decodes a part twice).
    """

    def __init__(self, limit=_CACHE_LIMIT):
        self._limit = limit
        self._constants = {}   # the constant part's bytes -> its decoded fields (a tuple)

    def __len__(self):
        return len(self._constants)

    def decode(self, data):
        """The SkillProgress list of a serialized TreeProgress (``genpy.DeserializationError`` when malformed)."""
        try:
            return self._decode(data)
        except (struct.error, ValueError) as exc:
            raise genpy.DeserializationError(exc) from None

    def _decode(self, data):
        codecs.lookup_error("rosmsg").msg_type = msgs.TreeProgress._type
        constants = self._constants
        if len(constants) > self._limit:
            constants.clear()
        u32 = _U32.unpack_from
        dynamic = _DYNAMIC.unpack_from
        new = object.__new__
        node_class = msgs.SkillProgress
        size = len(data)
        (count,) = u32(data, 0)
        pos = 4
        nodes = []
        append = nodes.append
        for _ in range(count):
            start = pos
            pos += 4 + u32(data, pos)[0] + 4         # robot, task_id, id
            pos += 4 + u32(data, pos)[0] + 2         # parent_label, parent_id
            pos += 4 + u32(data, pos)[0]             # type
            pos += 4 + u32(data, pos)[0]             # label
            (n_params,) = u32(data, pos)
            pos += 4
            for _ in range(n_params):
                pos += 4 + u32(data, pos)[0]
            pos += 4 + u32(data, pos)[0]             # processor
            if pos > size:
                raise ValueError(f"buffer too short: {size} bytes")
            key = data[start:pos]
            fields = constants.get(key)
            if fields is None:
                fields = constants[key] = _decode_constants(key)
            p = new(node_class)
            (p.robot, p.task_id, p.id, p.parent_label, p.parent_id, p.type, p.label, params, p.processor) = fields
            p.params = [_param(text) for text in params] if params else []
            p.state, p.progress_code, p.progress_period, p.progress_time = dynamic(data, pos)
            (length,) = u32(data, pos + 12)
            pos += 16
            end = pos + length
            if end > size:
                raise ValueError(f"buffer too short: {size} bytes")
            p.progress_message = data[pos:end].decode("utf-8", "rosmsg")
            pos = end
            append(p)
        return nodes


def _param(text):
    param = object.__new__(msgs.Param)
    param.param = text
    return param


def _decode_constants(data):
    """The constant fields of one node from their bytes (see :class:`ProgressDecoder`)."""
    u32 = _U32.unpack_from
    pos = 0

    def string():
        nonlocal pos
        (length,) = u32(data, pos)
        pos += 4 + length
        return data[pos - length:pos].decode("utf-8", "rosmsg")

    robot = string()
    task_id, node_id = _I16X2.unpack_from(data, pos)
    pos += 4
    parent_label = string()
    (parent_id,) = _I16.unpack_from(data, pos)
    pos += 2
    node_type = string()
    label = string()
    (n_params,) = u32(data, pos)
    pos += 4
    params = tuple(string() for _ in range(n_params))
    processor = string()
    return robot, task_id, node_id, parent_label, parent_id, node_type, label, params, processor


_DECODER = ProgressDecoder()


class DecodedTreeProgress(msgs.TreeProgress):
    """The TreeProgress class to give ``rospy.Subscriber`` instead of ``skiros2_msgs.msg.TreeProgress`` (same
    ``_type`` and ``_md5sum``): its ``deserialize`` is :class:`ProgressDecoder`'s (one cache for the process), and
    returns a plain ``skiros2_msgs.msg.TreeProgress`` (rospy hands the callbacks what ``deserialize`` returns), so
    that callbacks see exactly the class genpy would give them."""

    def deserialize(self, str):  # noqa: A002 - genpy's parameter name
        msg = object.__new__(msgs.TreeProgress)
        msg.progress = _DECODER.decode(str)
        return msg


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
