"""The spatial reasoner's link to tf: one batched broadcaster and a non-blocking tf2 buffer.

``RosTf`` is what the reasoner uses in a ROS node; tests give the reasoner any object with the
same four methods (``publish``, ``lookup``, ``now``, ``close``).
"""

import threading

import rospy
import tf2_ros
from tf2_msgs.msg import TFMessage

import skiros2_common.tools.logger as log

_TAG = "AauSpatialReasoner"


_SLOT = TFMessage.transforms       # the slot descriptor of the generated class


class _Raw:
    __slots__ = ("data",)

    def __init__(self, data):
        self.data = data


def _get_transforms(self):
    value = _SLOT.__get__(self)
    if isinstance(value, _Raw):
        _SLOT.__set__(self, [])
        TFMessage.deserialize(self, value.data)
        value = _SLOT.__get__(self)
    return value


class LazyTFMessage(TFMessage):
    """A tf2_msgs/TFMessage decoded on first access to ``transforms``.

    rospy decodes a topic with the class of its first subscriber in the process and hands the same object to
    every subscriber, so this class behaves as a TFMessage for everyone; the reasoner reads the sender from the
    connection header and never decodes its own 1000-frame messages. No ``__slots__`` here on purpose: genpy
    uses ``self.__slots__`` (TFMessage's) to print and compare.
    """

    transforms = property(_get_transforms, _SLOT.__set__)

    def deserialize(self, str):  # noqa: A002 - genpy's signature
        _SLOT.__set__(self, _Raw(bytes(str)))
        return self


def _pose_of(transform):
    t, r = transform.translation, transform.rotation
    return (t.x, t.y, t.z), (r.x, r.y, r.z, r.w)


class RosTf:
    """tf2 input and output for the spatial reasoner.

    Args:
        skip_own: drop the tf messages this node publishes itself (the world model server knows its
            own frames, so it does not decode its own 1000-frame messages 25 times a second).
        cache_time: seconds of tf history kept.

    Lookups never wait unless given a timeout: ``lookup`` uses ``Time(0)`` (the latest data).
    """

    def __init__(self, skip_own=True, cache_time=10.0):
        self.buffer = tf2_ros.Buffer(rospy.Duration(cache_time), debug=False)
        self._broadcaster = tf2_ros.TransformBroadcaster()
        self._own = rospy.get_name() if skip_own else None
        self._time_check = threading.Lock()
        self._last_now = rospy.Time.now()
        # LazyTFMessage: a message is decoded only if it is not our own (the connection header says who sent it).
        self._subs = [rospy.Subscriber("/tf", LazyTFMessage, self._on_tf, callback_args=False, queue_size=None,
                                       buff_size=1 << 22),
                      rospy.Subscriber("/tf_static", LazyTFMessage, self._on_tf, callback_args=True,
                                       queue_size=None, buff_size=1 << 22)]

    def _on_tf(self, msg, static):
        who = msg._connection_header.get("callerid", "default_authority")
        if who == self._own:
            return
        self._check_time_jump()
        try:
            transforms = msg.transforms
        except Exception as e:  # noqa: BLE001 - a malformed message from another node must not stop us
            log.warn(_TAG, f"Dropping a malformed tf message from {who}: {e}")
            return
        setter = self.buffer.set_transform_static if static else self.buffer.set_transform
        for t in transforms:
            try:
                setter(t, who)
            except Exception as e:  # noqa: BLE001 - tf2 rejects bad transforms with various errors
                log.debug(_TAG, f"tf2 rejected {t.header.frame_id}->{t.child_frame_id} from {who}: {e}")

    def _check_time_jump(self):
        with self._time_check:
            now = rospy.Time.now()
            if now < self._last_now:
                log.warn(_TAG, "Time jumped back; clearing the tf buffer")
                self.buffer.clear()
            self._last_now = now

    def publish(self, transforms):
        """Sends the transforms in one tf2_msgs/TFMessage."""
        self._broadcaster.sendTransform(transforms)

    def remember(self, transform):
        """Puts one of our own frames into the buffer (as static: it changes only when we change it), since
        our own messages are not decoded. Lookups through frames others publish below ours need it."""
        if self._own is None:
            return
        try:
            self.buffer.set_transform_static(transform, "skiros2_own_frames")
        except Exception as e:  # noqa: BLE001 - tf2 rejects bad transforms with various errors
            log.debug(_TAG, f"tf2 rejected our frame {transform.child_frame_id}: {e}")

    def now(self):
        return rospy.Time.now()

    def lookup(self, target, source, timeout=0.0):
        """The pose of ``source`` in ``target`` as ``((x, y, z), (qx, qy, qz, qw))``, or None.

        With timeout 0 (the default) it answers from what the buffer holds now and never waits.
        """
        time0 = rospy.Time(0)
        try:
            if timeout > 0:
                if not self.buffer.can_transform(target, source, time0, rospy.Duration(timeout)):
                    return None
            elif not self.buffer.can_transform_core(target, source, time0)[0]:
                return None
            return _pose_of(self.buffer.lookup_transform_core(target, source, time0).transform)
        except (tf2_ros.TransformException, rospy.ROSException, rospy.ROSInterruptException):
            return None

    def close(self):
        for sub in self._subs:
            sub.unregister()
        self._subs = []
