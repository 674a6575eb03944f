"""The services of a skill manager node: ``~command`` (SkillCommand) and ``~get_skills`` (ResourceGetDescriptions).

``~command`` takes ``start`` (``execution_id`` -1: a new task from ``skills``; an id: resume it), ``pause``,
``preempt`` (returns when the task ended) and ``tick_once``; the response carries the execution id acted on. A
refused command (unknown action, skill, parameter or task, a value of the wrong type, NaN or infinity, malformed
JSON) answers ``ok: False, execution_id: -1`` and logs why.
"""

from __future__ import annotations

import traceback

import skiros2_common.ros.utils as utils
import skiros2_common.tools.logger as log
from skiros2_skill.core.skill_holder import SkillHolder
from skiros2_skill.core.task_builder import CommandError

from .progress import i16

__all__ = ["CommandServer"]

_TAG = "SkillManager"


class CommandServer:
    """Advertises ``~command`` and ``~get_skills`` for a SkillManager.

    Args:
        manager: the SkillManager (its skills are loaded: ``~get_skills`` is what clients wait for).
        name: the node name (the ``manager`` of the SkillHolders it makes).
    """

    def __init__(self, manager, name):
        import rospy

        import skiros2_msgs.srv as srvs

        self.manager = manager
        self.name = name
        self._srvs = srvs
        self._command_srv = rospy.Service("~command", srvs.SkillCommand, self.on_command)
        self._get_skills_srv = rospy.Service("~get_skills", srvs.ResourceGetDescriptions, self.on_get_skills)

    def on_get_skills(self, _req):
        """The loaded skills: type, implementation name, parameters (JSON, defaults)."""
        return self._srvs.ResourceGetDescriptionsResponse(list=[h.toMsg() for h in self.manager.skills.values()])

    def on_command(self, req):
        """Carries out a SkillCommand request; never raises (a refused command answers ``ok: False``)."""
        srvs = self._srvs
        Request = srvs.SkillCommandRequest
        action = req.action
        author = req.author or "unknown"
        try:
            if action == Request.START:
                if req.execution_id == -1:
                    holders = self._holders(req.skills)
                    tid = self.manager.add_task(holders, author, start=True)
                else:
                    tid = self.manager.execute_task(req.execution_id)
                log.info(_TAG, f"~command start from {author}: task {tid}")
                return srvs.SkillCommandResponse(ok=True, execution_id=i16(tid))
            if action == Request.PAUSE:
                self.manager.pause(req.execution_id)
                return srvs.SkillCommandResponse(ok=True, execution_id=req.execution_id)
            if action == Request.PREEMPT:
                self.manager.preempt_task(req.execution_id)
                log.info(_TAG, f"~command preempt from {author}: task {req.execution_id}")
                return srvs.SkillCommandResponse(ok=True, execution_id=req.execution_id)
            if action == Request.TICK_ONCE:
                holders = self._holders(req.skills) if req.skills and req.execution_id == -1 else None
                ids = self.manager.tick_once(req.execution_id, holders, author)
                tid = ids[0] if holders else req.execution_id
                return srvs.SkillCommandResponse(ok=True, execution_id=i16(tid))
            log.error(_TAG, f"~command from {author}: unknown action '{action}' (use start, pause, preempt or "
                            "tick_once)")
        except CommandError as exc:
            log.error(_TAG, f"~command {action} from {author} refused: {exc}")
        except Exception as exc:  # noqa: BLE001 - skill code runs here (description constructors); nor may a bug
            # take the service down
            log.error(_TAG, f"~command {action} from {author} failed: {type(exc).__name__}: {exc}\n"
                            f"{traceback.format_exc()}")
        return srvs.SkillCommandResponse(ok=False, execution_id=-1)

    def _holders(self, descriptions):
        holders = []
        for d in descriptions:
            try:
                params = utils.deserializeParamMap(d.params)
            except utils.DeserializationError as exc:
                raise CommandError(f"skill {d.type}:{d.name}: malformed param JSON: {exc}") from None
            holders.append(SkillHolder(self.name, d.type, d.name, params))
        return holders
