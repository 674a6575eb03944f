"""The simulation: a pybullet world built from a world file, its robots and their motions, stepped at a fixed rate.

Everything here runs on one thread (the thread that created the ``Simulation``): pybullet clients are not
thread-safe. Other threads hand over work through ``skiros2_examples.sim.core.work_queue``.
"""

import math
import os
import shutil
import tempfile
import traceback

from skiros2_common.core import geometry as geo

from .arm_ik import ArmIk
from .grasps import Grasps
from .models import MODELS
from .motions import ABORTED, CANCELLED
from .robot import MobilePanda
from .robot_urdf import mobile_panda_urdf
from .world import Obstacle, SimObject

__all__ = ["Simulation", "TIME_STEP"]

TIME_STEP = 1.0 / 240.0
"""Seconds of simulated time per step (pybullet's default)."""
SETTLE_TIME = 0.3
"""Seconds simulated at start so that objects come to rest before the start state is saved."""
_PARKED = ((50.0, 50.0, -5.0), (0.0, 0.0, 0.0, 1.0))   # where a disabled obstacle waits


class Simulation:
    """A world file as a pybullet simulation.

    Args:
        world: a ``World`` (``world.load_world``).
        gui: open pybullet's window (needs a display) instead of running headless (DIRECT).
        hard_force_limit: N at the wrist above which an arm motion stops and aborts.
        enabled_obstacles: names of the obstacles to put in place (None: those the file enables).
        urdf_dir: where the robots' generated URDF files are written (default: a temporary folder).
    """

    def __init__(self, world, gui=False, hard_force_limit=60.0, enabled_obstacles=None, urdf_dir=None):
        import pybullet
        import pybullet_data
        from pybullet_utils import bullet_client

        if gui and not os.environ.get("DISPLAY"):
            # pybullet itself would end the process ("cannot connect to X server")
            raise ValueError("the pybullet window needs a display and DISPLAY is not set: run headless (gui:=false) "
                             "or on a desktop (or under Xvfb)")
        self.world = world
        self.pybullet = pybullet
        self.data_path = pybullet_data.getDataPath()
        self.p = bullet_client.BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)
        self.p.setAdditionalSearchPath(self.data_path)
        self.p.setGravity(0, 0, -9.81)
        self.p.setTimeStep(TIME_STEP)
        if gui:
            self.p.configureDebugVisualizer(pybullet.COV_ENABLE_GUI, 0)
        self.hard_force_limit = hard_force_limit
        self.time = 0.0
        self.steps = 0
        self._own_dir = urdf_dir is None
        self.urdf_dir = urdf_dir or tempfile.mkdtemp(prefix="skiros2_sim_")
        self.bodies = {}                 # name -> body id (every named thing)
        self.p.loadURDF("plane.urdf")
        for ws in world.workstations:
            (x, y, _), q = ws.pose.pose()
            self.bodies[ws.name] = self.p.loadURDF(MODELS[ws.model].urdf, (x, y, 0.0), q, useFixedBase=True)
        for c in world.containers():
            m = MODELS[c.model]
            pose = world.pose_in_map(c.name)
            self.bodies[c.name] = self.p.loadURDF(m.urdf, pose[0], pose[1], useFixedBase=True, globalScaling=m.scale)
        movable = {}
        for o in world.objects():
            m = MODELS[o.model]
            pose = world.pose_in_map(o.name)
            body = self.p.loadURDF(m.urdf, pose[0], pose[1], globalScaling=m.scale)
            if o.color:
                self.p.changeVisualShape(body, -1, rgbaColor=o.color)
            self.p.changeDynamics(body, -1, lateralFriction=1.0)
            movable[body] = o.name
            self.bodies[o.name] = body
        enabled = {o.name for o in world.obstacles if o.enabled} if enabled_obstacles is None \
            else set(enabled_obstacles)
        unknown = enabled - {o.name for o in world.obstacles}
        if unknown:
            raise ValueError(f"no obstacle {', '.join(sorted(unknown))} in {world.source} "
                             f"(obstacles: {', '.join(o.name for o in world.obstacles) or 'none'})")
        for o in world.obstacles:
            half = [s / 2 for s in o.size]
            shape = self.p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
            visual = self.p.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=o.color)
            pose = o.pose.pose() if o.name in enabled else _PARKED
            self.bodies[o.name] = self.p.createMultiBody(0.0, shape, visual, pose[0], pose[1])
        self.grasps = Grasps(self.p, movable)
        self.robots = {}
        self.urdfs = {}
        for spec in world.robots:
            urdf = mobile_panda_urdf(spec.name + "/", spec.name, self.data_path)
            path = os.path.join(self.urdf_dir, f"{spec.name}.urdf")
            with open(path, "w", encoding="utf-8") as f:
                f.write(urdf)
            self.urdfs[spec.name] = urdf
            body = self.p.loadURDF(path, useFixedBase=True)
            robot = MobilePanda(self.p, body, spec.name, ArmIk(self.data_path, bullet_client, pybullet))
            robot.place(spec.start.x, spec.start.y, spec.start.yaw)
            self.robots[spec.name] = robot
            self.bodies[spec.name] = body
        self._motions = {}               # (robot name, channel) -> Motion
        for _ in range(int(SETTLE_TIME / TIME_STEP)):
            self.step()
        self.time, self.steps = 0.0, 0
        for robot in self.robots.values():
            robot.wrench.zero()
        self._saved = self.p.saveState()
        self._saved_targets = {name: r.targets() for name, r in self.robots.items()}

    # --- stepping -------------------------------------------------------------------------------------
    def step(self):
        """One step: every motion advances, the motors get their targets, pybullet steps, sensors are read."""
        for key, motion in list(self._motions.items()):
            try:
                motion.advance(TIME_STEP)
            except Exception as exc:  # a bug in one motion ends that motion, not the simulation
                motion.robot.hold_here()
                motion.finish(ABORTED, f"the simulator failed on this command: {type(exc).__name__}: {exc}\n"
                                       f"{traceback.format_exc()}")
            if motion.done:
                del self._motions[key]
        for robot in self.robots.values():
            robot.apply()
        self.p.stepSimulation()
        for robot in self.robots.values():
            robot.read_sensor()
        self.time += TIME_STEP
        self.steps += 1

    def run(self, seconds):
        """Steps for ``seconds`` of simulated time (tests, scripts)."""
        for _ in range(max(1, round(seconds / TIME_STEP))):
            self.step()

    def start(self, robot_name, motion):
        """Starts a motion of a robot; the robot's motion on the same channel (if any) is cancelled first."""
        key = (robot_name, motion.channel)
        previous = self._motions.get(key)
        if previous is not None and not previous.done:
            previous.robot.hold_here()
            previous.finish(CANCELLED, "replaced by a newer command")
        self._motions[key] = motion
        return motion

    def active_motions(self):
        """The motions not ended yet."""
        return [m for m in self._motions.values() if not m.done]

    # --- the world ------------------------------------------------------------------------------------
    def reset(self):
        """Back to the start: every motion cancelled, grasps released, bodies where they were after settling."""
        for motion in self._motions.values():
            if not motion.done:
                motion.finish(CANCELLED, "the world was reset")
        self._motions.clear()
        self.grasps.release_all()
        self.p.restoreState(self._saved)
        for name, robot in self.robots.items():
            robot.set_targets(self._saved_targets[name])
            robot.wrench.zero()

    def set_pose(self, name, pose):
        """Moves a movable object or an obstacle to ``pose`` in map (at rest).

        Raises:
            KeyError: no such object or obstacle (the message lists them).
            ValueError: the pose is not finite, or the object is held by a robot.
        """
        thing = self.world.find(name)
        if not isinstance(thing, (SimObject, Obstacle)):
            names = [o.name for o in (*self.world.objects(), *self.world.obstacles)]
            raise KeyError(f"no object or obstacle '{name}' (there are: {', '.join(names) or 'none'})")
        position, orientation = pose
        if not geo.is_finite(list(position) + list(orientation)):
            raise ValueError(f"the pose of {name} is not finite: {pose}")
        holder = self.grasps.holder_of(name)
        if holder:
            raise ValueError(f"{name} is held by {holder}: open its gripper first")
        body = self.bodies[name]
        self.p.resetBasePositionAndOrientation(body, position, geo.q_normalize(orientation))
        self.p.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0))

    def pose(self, name):
        """The pose in map of an object, obstacle, container or robot base; of a workstation: its top's centre."""
        thing = self.world.find(name)
        if thing is None:
            raise KeyError(f"nothing called '{name}' in the simulation")
        if name in self.robots:
            return self.robots[name].link_pose(self.robots[name].frames.base)
        if isinstance(thing, (SimObject, Obstacle)) or name in (c.name for c in self.world.containers()):
            position, orientation = self.p.getBasePositionAndOrientation(self.bodies[name])
            return tuple(position), tuple(orientation)
        return self.world.pose_in_map(name)

    def moving_frames(self):
        """[(name, pose in map)] of the objects and obstacles (they move)."""
        return [(n, self.pose(n)) for n in (*(o.name for o in self.world.objects()),
                                             *(o.name for o in self.world.obstacles))]

    def fixed_frames(self):
        """[(name, pose in map)] of the workstations (table tops) and containers."""
        return [(n, self.pose(n)) for n in (*(w.name for w in self.world.workstations),
                                             *(c.name for c in self.world.containers()))]

    def object_at_rest(self, name, speed=1e-3):
        """True if the object moves slower than ``speed`` (m/s)."""
        linear, _ = self.p.getBaseVelocity(self.bodies[name])
        return math.sqrt(sum(v * v for v in linear)) < speed

    def camera_image(self, width=960, height=600, target=(0.0, 0.0, 0.6), distance=3.2, yaw=40.0, pitch=-35.0):
        """An RGB picture of the scene (rows of (r, g, b) bytes as a numpy array, height x width x 3)."""
        import numpy as np

        view = self.p.computeViewMatrixFromYawPitchRoll(target, distance, yaw, pitch, 0.0, 2)
        projection = self.p.computeProjectionMatrixFOV(50.0, width / height, 0.05, 20.0)
        _, _, rgba, _, _ = self.p.getCameraImage(width, height, view, projection,
                                                 renderer=self.pybullet.ER_TINY_RENDERER,
                                                 lightDirection=(1.0, 1.5, 3.0), shadow=1)
        return np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]

    def close(self):
        """Disconnects pybullet and removes the generated files."""
        for robot in self.robots.values():
            robot.ik.close()
        try:
            self.p.disconnect()
        except Exception:  # already disconnected (the GUI window was closed)
            pass
        if self._own_dir:
            shutil.rmtree(self.urdf_dir, ignore_errors=True)
