"""SkillHolder and its message form, at the original's import path.

.. code-block:: python

    from skiros2_skill.ros.utils import SkillHolder, deserialize_skill

The class and its JSON live in :mod:`skiros2_skill.core.skill_holder` (no ROS there: the task planner's core uses
it); this module re-exports them and adds :func:`holder_from_msg`.
"""

from __future__ import annotations

import skiros2_common.ros.utils as utils
from skiros2_skill.core.skill_holder import DeserializationError, SkillHolder, copy_params, deserialize_skill

__all__ = ["DeserializationError", "SkillHolder", "copy_params", "deserialize_skill", "holder_from_msg"]


def holder_from_msg(msg, manager=""):
    """A SkillHolder from a ``skiros2_msgs/ResourceDescription`` (params decoded from their JSON).

    Raises:
        DeserializationError: a param's JSON is malformed.
    """
    return SkillHolder(manager, msg.type, msg.name, utils.deserializeParamMap(msg.params))
