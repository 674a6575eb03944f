"""Skills on world model elements: the paper's pick (inferred parameters through relations), hold conditions,
locked devices, alternative implementations."""

from skiros2_common.core.abstract_skill import ParamOptions, SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.world_element import Element

from . import journal


class Pick(SkillDescription):
    """The paper's pick: Arm and Object given; Gripper and Container inferred."""

    def createDescription(self):
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Required)
        self.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Inferred)
        self.addParam("Container", Element("skiros:Location"), ParamTypes.Inferred)
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Required)
        self.addPreCondition(self.getRelationCond("ArmHasGripper", "skiros:hasA", "Arm", "Gripper", True))
        self.addPreCondition(self.getPropCond("EmptyHanded", "skiros:ContainerState", "Gripper", "=", "Empty", True))
        self.addPreCondition(self.getRelationCond("ObjectInContainer", "skiros:contain", "Container", "Object", True))
        self.addPostCondition(self.getRelationCond("Holding", "skiros:contain", "Gripper", "Object", True))


class pick_fake(PrimitiveBase):
    """Moves the object from the container into the gripper (in the world model)."""

    grounded = []

    def createDescription(self):
        self.setDescription(Pick(), self.__class__.__name__)

    def execute(self):
        p = self.params
        pick_fake.grounded.append({k: p[k].value.id for k in ("Arm", "Gripper", "Container", "Object", "Robot")})
        self._wmi.set_relation(p["Container"].value.id, "skiros:contain", p["Object"].value.id, False)
        self._wmi.set_relation(p["Gripper"].value.id, "skiros:contain", p["Object"].value.id, True)
        gripper = self._wmi.get_element(p["Gripper"].value.id)  # a fresh copy: the param is synced next tick
        gripper.setProperty("skiros:ContainerState", "Full")
        self._wmi.update_element_properties(gripper)
        return self.success("picked")


class Goto(SkillDescription):
    """Drive to ``Target``; ``Start`` is where the robot is (inferred, re-grounded when stale: issue #116)."""

    def createDescription(self):
        self.addParam("Start", Element("skiros:Location"), ParamTypes.Inferred)
        self.addParam("Target", Element("skiros:Location"), ParamTypes.Required)
        self.addPreCondition(self.getRelationCond("RobotAtStart", "skiros:at", "Robot", "Start", True))
        self.addPostCondition(self.getRelationCond("RobotAtTarget", "skiros:at", "Robot", "Target", True))


class goto(PrimitiveBase):
    starts = []

    def createDescription(self):
        self.setDescription(Goto(), self.__class__.__name__)

    def execute(self):
        p = self.params
        goto.starts.append(p["Start"].value.id)
        self._wmi.set_relation(p["Robot"].value.id, "skiros:at", p["Start"].value.id, False)
        self._wmi.set_relation(p["Robot"].value.id, "skiros:at", p["Target"].value.id, True)
        return self.success("arrived")


class Watch(SkillDescription):
    """Runs while ``Device``'s skiros:StateProperty is "Ok" (a hold condition)."""

    def createDescription(self):
        self.addParam("Device", Element("skiros:DepthCamera"), ParamTypes.Inferred)
        self.addParam("Name", "watch", ParamTypes.Optional)
        self.addHoldCondition(self.getPropCond("DeviceOk", "skiros:StateProperty", "Device", "=", "Ok", True))


class watch(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Watch(), self.__class__.__name__)

    def execute(self):
        journal.record("execute", self.params["Name"].value)
        return self.step("watching")

    def onPreempt(self):
        journal.record("preempt", self.params["Name"].value)
        return self.fail("Preempted", -1)

    def onEnd(self):
        journal.record("end", self.params["Name"].value)
        return True


class UseCamera(SkillDescription):
    """Locks a camera while it runs ``Ticks`` ticks (ParamOptions.Lock)."""

    def createDescription(self):
        self.addParam("Camera", Element("skiros:DepthCamera"), ParamTypes.Inferred, [ParamOptions.Lock])
        self.addParam("Ticks", 3, ParamTypes.Optional)
        self.addParam("Name", "use_camera", ParamTypes.Optional)


class use_camera(PrimitiveBase):
    seen_state = []

    def createDescription(self):
        self.setDescription(UseCamera(), self.__class__.__name__)

    def onStart(self):
        self.count = 0
        return True

    def execute(self):
        self.count += 1
        cam = self.params["Camera"].value
        use_camera.seen_state.append((self.params["Name"].value, cam.id, cam.getProperty("skiros:StateProperty").value))
        if self.count < self.params["Ticks"].value:
            return self.step("using")
        return self.success("used")


class Navigate(SkillDescription):
    """Two implementations: ``navigate_fly`` needs a robot that can fly (its own pre condition), ``navigate_drive``
    does not; ``navigate_teleport`` needs a teleporter (grounding fails)."""

    def createDescription(self):
        self.addParam("Target", Element("skiros:Location"), ParamTypes.Required)


class navigate_fly(PrimitiveBase):
    used = []

    def createDescription(self):
        self.setDescription(Navigate(), self.__class__.__name__)
        self.addPreCondition(self.getPropCond("CanFly", "skiros:CanFly", "Robot", "=", True, True))

    def execute(self):
        navigate_fly.used.append(self.__class__.__name__)
        return self.success("flown")


class navigate_teleport(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Navigate(), self.__class__.__name__)

    def modifyDescription(self, skill):
        skill.params.addParam("Teleporter", Element("skiros:LargeBox", "teleporter"), ParamTypes.Inferred)

    def execute(self):
        navigate_fly.used.append(self.__class__.__name__)
        return self.success("teleported")


class navigate_drive(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Navigate(), self.__class__.__name__)

    def execute(self):
        navigate_fly.used.append(self.__class__.__name__)
        return self.success("driven")
