"""The names and codes every SkiROS2 package shares: the scene root, the relation and property keys of the base
ontology that code depends on, progress codes and the task manager's result codes.

One place for each, so that a name is written once: ``from skiros2_common.core.vocabulary import SCENE_ROOT``.
"""

__all__ = [
    "BASE_FRAME_ID", "CONTAIN", "DISCRETE_REASONER", "FRAME_ID", "HAS_A", "HAS_SKILL", "HAS_TEMPLATE",
    "LINKED_TO_FRAME_ID", "ORIENTATION_KEYS", "POSE_KEYS", "POSITION_KEYS", "PUBLISH_TF", "PUSH_TO_FRAME_ID",
    "SCENE_PROPERTY", "SCENE_ROOT", "SIZE_KEYS", "SKILL_MGR", "SPATIALLY_RELATED", "STATE_PROPERTY", "TEMPLATE",
    "TF_TIME_STAMP", "VELOCITY_KEYS", "Progress", "TaskResult",
]

# --- individuals and relations ------------------------------------------------------------------------------
SCENE_ROOT = "skiros:Scene-0"
"""The id of the root of every scene."""
SCENE_PROPERTY = "skiros:sceneProperty"
"""The top of the relations that make up the scene tree (spatial, skill and robot relations)."""
SPATIALLY_RELATED = "skiros:spatiallyRelated"
"""The top of the spatial relations (``contain``, ``hasA``): they form the tf tree, never a cycle."""
CONTAIN = "skiros:contain"
HAS_A = "skiros:hasA"
HAS_SKILL = "skiros:hasSkill"
HAS_TEMPLATE = "skiros:hasTemplate"

# --- properties ----------------------------------------------------------------------------------------------
POSITION_KEYS = ("skiros:PositionX", "skiros:PositionY", "skiros:PositionZ")
ORIENTATION_KEYS = ("skiros:OrientationX", "skiros:OrientationY", "skiros:OrientationZ", "skiros:OrientationW")
"""A unit quaternion ``(x, y, z, w)``, the order of geometry_msgs and tf."""
SIZE_KEYS = ("skiros:SizeX", "skiros:SizeY", "skiros:SizeZ")
VELOCITY_KEYS = ("skiros:VelocityX", "skiros:VelocityY", "skiros:VelocityZ")
POSE_KEYS = POSITION_KEYS + ORIENTATION_KEYS + SIZE_KEYS
"""The properties that must hold finite numbers (the world model refuses NaN and infinity there)."""
FRAME_ID = "skiros:FrameId"
BASE_FRAME_ID = "skiros:BaseFrameId"
LINKED_TO_FRAME_ID = "skiros:LinkedToFrameId"
PUSH_TO_FRAME_ID = "skiros:PushToFrameId"
PUBLISH_TF = "skiros:PublishTf"
TF_TIME_STAMP = "skiros:TfTimeStamp"
TEMPLATE = "skiros:Template"
DISCRETE_REASONER = "skiros:DiscreteReasoner"
SKILL_MGR = "skiros:SkillMgr"
STATE_PROPERTY = "skiros:StateProperty"


class Progress:
    """Progress codes of skills (``SkillProgress.progress_code``), reference §3.9.

    ``start`` sets 0 and each ``step``/``success`` adds one; failures are negative.
    """

    START = 0
    END = 1
    """The root of a task that ended (``-END`` when it failed)."""
    PRECONDITION_FAILED = -1
    HOLD_CONDITION_FAILED = -2
    PREEMPTED = -1
    TASK_PLAN_PREEMPTED = -100
    SERVER_UNREACHABLE = -101
    """An action server (PrimitiveActionClient) or the task manager (task_plan) could not be reached or failed."""
    START_EXCEPTION = -404
    TICK_EXCEPTION = -405
    PREEMPT_EXCEPTION = -406


class TaskResult:
    """``AssignTask`` result codes of the task manager (reference §6.4)."""

    FAILED = 1
    """Planning failed (no plan, planner missing, bad goal): the message says why."""
    NOTHING_TO_DO = 2
    """The goal holds already: an empty plan."""
    PLAN = 3
    """A plan: the message is its skill tree as JSON."""
