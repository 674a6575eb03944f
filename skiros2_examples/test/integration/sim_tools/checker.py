"""Checks, independently of the demo runner, where an object is: in the simulation and in the world model.

    python3 checker.py OBJECT_LABEL CONTAINER_LABEL

Prints one JSON line: the object's and the container's positions in map from the simulator's tf frames
(skiros:PerceptionFrameId), the position the world model's frame of the object has on tf (published by the
spatial reasoner from the world model), and the ids of the elements that contain the object in the world model.
"""

import json
import sys

import rospy
import tf2_ros

from skiros2_common.core.world_element import Element
from skiros2_world_model.ros.world_model_interface import WorldModelInterface


def position(buffer, frame):
    t = buffer.lookup_transform("map", frame, rospy.Time(0), rospy.Duration(5.0)).transform.translation
    return [t.x, t.y, t.z]


def main():
    obj_label, container_label = sys.argv[1], sys.argv[2]
    rospy.init_node("checker", anonymous=True, disable_signals=True)
    buffer = tf2_ros.Buffer()
    tf2_ros.TransformListener(buffer)
    wmi = WorldModelInterface("checker")
    obj = wmi.resolve_element(Element("skiros:Product", obj_label))
    container = wmi.resolve_element(Element("skiros:Location", container_label))
    name = obj.getProperty("skiros:PerceptionFrameId").value
    cname = container.getProperty("skiros:PerceptionFrameId").value
    print(json.dumps({"object": position(buffer, name), "container": position(buffer, cname),
                      "believed": position(buffer, obj.id), "container_id": container.id,
                      "parents": [r["src"] for r in obj.getRelations(pred="skiros:contain", obj="-1")]}), flush=True)
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
