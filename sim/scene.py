"""The PyBullet scene: ground plane, table, a fixed-base Franka Panda on the table and the pushable objects.

The world frame is the robot frame: the Panda's base is at the origin on the table top (``table/table.urdf``, top
0.625 above its base, placed so the top is z = 0). Objects are simple primitives with the paper's size, mass and
friction. Objects that are not (yet) on the table are *parked* far off it, on the ground plane, so the set of bodies
never changes and ``save_state``/``restore_state`` stay valid.

Arm control (``/work/shared/reference/panda-world.md`` pitfalls 1-5): inverse kinematics of link 11
(``panda_grasptarget``, between the fingertips) at a fixed tool-down orientation (roll pi: the fingers span y, which
is the paper's pushing quaternion (0.93, -0.38, 0, 0) of ``panda_link8`` once the hand's -45 degree yaw is added),
with **9-entry** null-space lists (7 arm joints + 2 fingers; 7-entry lists are silently ignored) whose rest pose is
the home configuration, ``maxNumIterations`` 100 and ``residualThreshold`` 1e-5; joints are servoed with position
control (gain 0.1, the URDF effort limits) and the fingers are held closed. The null-space solver leaves a static
error of 1-2 mm, which is why the world reports the *measured* end-effector position.

Determinism: the engine draws no random numbers; with ``deterministicOverlappingPairs`` and the same command
sequence two runs give the same poses.
"""

from __future__ import annotations

import functools
import math
import os
from typing import Any, Callable, Iterable

import numpy as np
import pybullet
import pybullet_data

from sim.config import CameraConfig, ObjectSpec, WorldConfig

ARM_JOINTS = tuple(range(7))
FINGER_JOINTS = (9, 10)
EE_LINK = 11
TOOL_DOWN = pybullet.getQuaternionFromEuler((math.pi, 0.0, 0.0))
IK_SEED = (0.0, -0.3, 0.0, -2.4, 0.0, 2.1, 0.785)
"""The joint configuration the home configuration is solved from."""
TABLE_HEIGHT = 0.625
PARKING_X = -3.0


class PhysicsClient:
    """pybullet's functions bound to one physics server.

    Like ``pybullet_utils.bullet_client.BulletClient`` without its disconnect-on-garbage-collection, which can hit a
    later connection that was given the same id.
    """

    def __init__(self, mode: int) -> None:
        self.id = pybullet.connect(mode)
        if self.id < 0:
            raise RuntimeError("could not start a PyBullet physics server")

    def __getattr__(self, name: str) -> Callable[..., Any]:
        # made once per function and kept on the instance (the next lookup does not come here): the world calls a
        # few of them every physics step and control update
        bound = functools.partial(getattr(pybullet, name), physicsClientId=self.id)
        setattr(self, name, bound)
        return bound

    def connected(self) -> bool:
        return bool(pybullet.isConnected(physicsClientId=self.id))


class PandaScene:
    """Owns the physics client and every body in it."""

    def __init__(self, config: WorldConfig) -> None:
        if config.gui and not os.environ.get("DISPLAY"):
            raise ValueError("gui=True needs a display (DISPLAY is not set); use the default DIRECT mode")
        self.config = config
        self.client = PhysicsClient(pybullet.GUI if config.gui else pybullet.DIRECT)
        self._specs = {spec.name: spec for spec in config.objects}
        self._bodies: dict[str, int] = {}
        self._present: set[str] = set()
        self._present_names: tuple[str, ...] | None = None  # ``present``, made again after each change
        self.robot = -1
        self.home_joints = np.zeros(len(ARM_JOINTS))
        self._ik_limits: dict[str, list[float]] = {}

    # ----------------------------------------------------------------------------------------------- building
    def build(self, present_xy: dict[str, tuple[float, float]]) -> None:
        """(Re)create the whole scene; ``present_xy`` places the objects on the table at the start."""
        p = self.client
        p.resetSimulation()
        p.setAdditionalSearchPath(pybullet_data.getDataPath())
        p.setTimeStep(1.0 / self.config.physics_hz)
        p.setGravity(0.0, 0.0, -9.81)
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1)
        p.loadURDF("plane.urdf", (0.0, 0.0, -TABLE_HEIGHT))
        p.loadURDF("table/table.urdf", self.config.table_position)
        self.robot = p.loadURDF(
            "franka_panda/panda.urdf", (0.0, 0.0, 0.0), useFixedBase=True,
            flags=pybullet.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT,
        )
        for finger in FINGER_JOINTS:
            p.changeDynamics(self.robot, finger, lateralFriction=self.config.motion.finger_friction)
        self._ik_limits = self._joint_limits()
        self.home_joints = self._solve_home()
        self.reset_arm()
        self._bodies = {spec.name: self._create_object(spec) for spec in self.config.objects}
        self._present, self._present_names = set(), None
        for index, name in enumerate(self._bodies):
            if name in present_xy:
                self.place(name, present_xy[name])
            else:
                self.park(name, index)

    def _joint_limits(self) -> dict[str, list[float]]:
        movable = [*ARM_JOINTS, *FINGER_JOINTS]
        info = [self.client.getJointInfo(self.robot, joint) for joint in movable]
        lower = [float(i[8]) for i in info]
        upper = [float(i[9]) for i in info]
        return {"lower": lower, "upper": upper, "ranges": [u - lo for lo, u in zip(lower, upper)]}

    def _solve_home(self) -> np.ndarray:
        """Joint configuration of the home pose, solved by null-space IK from ``IK_SEED`` (rest pose = seed)."""
        for joint, angle in zip(ARM_JOINTS, IK_SEED):
            self.client.resetJointState(self.robot, joint, angle)
        solution = np.array(IK_SEED)
        for _ in range(3):
            solution = self._ik(self.config.motion.home, rest=solution)
            for joint, angle in zip(ARM_JOINTS, solution):
                self.client.resetJointState(self.robot, joint, angle)
        return solution

    def _create_object(self, spec: ObjectSpec) -> int:
        p = self.client
        if spec.shape == "box":
            half = [spec.dimensions[0] / 2.0] * 3
            collision = p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
            visual = p.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=spec.rgba)
        elif spec.shape == "cylinder":
            radius, height = spec.dimensions
            collision = p.createCollisionShape(pybullet.GEOM_CYLINDER, radius=radius, height=height)
            visual = p.createVisualShape(pybullet.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=spec.rgba)
        else:
            collision = p.createCollisionShape(pybullet.GEOM_SPHERE, radius=spec.dimensions[0])
            visual = p.createVisualShape(pybullet.GEOM_SPHERE, radius=spec.dimensions[0], rgbaColor=spec.rgba)
        body = p.createMultiBody(spec.mass, collision, visual, (PARKING_X, 0.0, 0.0))
        p.changeDynamics(
            body, -1, lateralFriction=spec.lateral_friction, rollingFriction=spec.rolling_friction,
            spinningFriction=spec.spinning_friction, restitution=0.0,
        )
        return body

    # ---------------------------------------------------------------------------------------------- objects
    def spec(self, name: str) -> ObjectSpec:
        return self._specs[name]

    @property
    def object_names(self) -> tuple[str, ...]:
        """Every object, in configuration order."""
        return tuple(self._bodies)

    @property
    def present(self) -> tuple[str, ...]:
        """The objects on the table, in configuration order."""
        if self._present_names is None:
            self._present_names = tuple(name for name in self._bodies if name in self._present)
        return self._present_names

    def place(self, name: str, xy: tuple[float, float]) -> None:
        """Put an object upright on the table at ``xy``, at rest."""
        self._teleport(name, (xy[0], xy[1], self._specs[name].height / 2.0))
        self._present.add(name)
        self._present_names = None

    def park(self, name: str, slot: int) -> None:
        """Take an object off the table (onto the ground, far away)."""
        self._teleport(name, (PARKING_X, 0.3 * slot, -TABLE_HEIGHT + self._specs[name].height / 2.0))
        self._present.discard(name)
        self._present_names = None

    def _teleport(self, name: str, position: tuple[float, float, float]) -> None:
        body = self._bodies[name]
        self.client.resetBasePositionAndOrientation(body, position, (0.0, 0.0, 0.0, 1.0))
        self.client.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    def object_pose(self, name: str) -> np.ndarray:
        """(x, y, z, qx, qy, qz, qw)."""
        position, orientation = self.client.getBasePositionAndOrientation(self._bodies[name])
        return np.array([*position, *orientation])

    def object_position(self, name: str) -> tuple[float, float, float]:
        position, _ = self.client.getBasePositionAndOrientation(self._bodies[name])
        return position

    # -------------------------------------------------------------------------------------------------- arm
    def reset_arm(self) -> None:
        """Teleport the arm to the home configuration and hold it there."""
        for joint, angle in zip(ARM_JOINTS, self.home_joints):
            self.client.resetJointState(self.robot, joint, angle)
        for finger in FINGER_JOINTS:
            self.client.resetJointState(self.robot, finger, 0.0)
        self.command_joints(self.home_joints)

    def ee_position(self) -> np.ndarray:
        state = self.client.getLinkState(self.robot, EE_LINK, computeForwardKinematics=True)
        return np.array(state[4])

    def at_rest(self, speed: float, spin: float) -> bool:
        """Every present object slower than ``speed`` (m/s) and ``spin`` (rad/s), every arm joint below ``spin``."""
        for name in self.present:
            linear, angular = self.client.getBaseVelocity(self._bodies[name])
            if max(abs(v) for v in linear) > speed or max(abs(w) for w in angular) > spin:
                return False
        return all(abs(state[1]) <= spin for state in self.client.getJointStates(self.robot, ARM_JOINTS))

    def joint_positions(self) -> np.ndarray:
        return np.array([s[0] for s in self.client.getJointStates(self.robot, ARM_JOINTS)])

    def _ik(self, target: Iterable[float], rest: np.ndarray) -> np.ndarray:
        motion = self.config.motion
        solution = self.client.calculateInverseKinematics(
            self.robot, EE_LINK, list(target), TOOL_DOWN,
            lowerLimits=self._ik_limits["lower"], upperLimits=self._ik_limits["upper"],
            jointRanges=self._ik_limits["ranges"], restPoses=[*rest, 0.0, 0.0],
            maxNumIterations=motion.ik_iterations, residualThreshold=motion.ik_residual,
        )
        return np.array(solution[: len(ARM_JOINTS)])

    def command_ee(self, target: np.ndarray) -> None:
        """Servo the end effector towards ``target`` (x, y, z) at the tool-down orientation."""
        self.command_joints(self._ik(target, rest=self.home_joints))

    def command_joints(self, angles: np.ndarray) -> None:
        joints, forces, gains = self._servo
        self.client.setJointMotorControlArray(
            self.robot, joints, pybullet.POSITION_CONTROL, targetPositions=[*angles, 0.0, 0.0], forces=forces, positionGains=gains,
        )

    @functools.cached_property
    def _servo(self) -> tuple[list[int], list[float], list[float]]:
        """The servo's joints, efforts and gains (the same every command)."""
        motion = self.config.motion
        forces = [*motion.arm_forces, motion.finger_force, motion.finger_force]
        return [*ARM_JOINTS, *FINGER_JOINTS], forces, [motion.position_gain] * (len(ARM_JOINTS) + len(FINGER_JOINTS))

    # ----------------------------------------------------------------------------------------------- engine
    def step(self) -> None:
        self.client.stepSimulation()

    def save_state(self) -> int:
        return self.client.saveState()

    def restore_state(self, state_id: int, present: Iterable[str]) -> None:
        """Restore physics state ``state_id``; ``present`` is the set of objects on the table at that time."""
        self.client.restoreState(stateId=state_id)
        self._present = set(present)
        self._present_names = None

    def camera_matrices(self, camera: CameraConfig) -> tuple[np.ndarray, np.ndarray]:
        """(view, projection) as ordinary 4x4 matrices (Bullet returns them column-major)."""
        view = self.client.computeViewMatrix(camera.eye, camera.target, camera.up)
        projection = self.client.computeProjectionMatrixFOV(
            camera.fov_deg, camera.width / camera.height, camera.near, camera.far
        )
        return (
            np.asarray(view, dtype=float).reshape(4, 4, order="F"),
            np.asarray(projection, dtype=float).reshape(4, 4, order="F"),
        )

    def render(self, camera: CameraConfig) -> tuple[np.ndarray, np.ndarray]:
        """RGB (h, w, 3) uint8 and OpenGL depth buffer (h, w) in [0, 1], TinyRenderer."""
        view, projection = self.camera_matrices(camera)
        _, _, rgba, depth, _ = self.client.getCameraImage(
            camera.width, camera.height, view.flatten(order="F").tolist(),
            projection.flatten(order="F").tolist(), renderer=pybullet.ER_TINY_RENDERER,
            flags=pybullet.ER_NO_SEGMENTATION_MASK,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(camera.height, camera.width, 4)[..., :3]
        return rgb, np.asarray(depth, dtype=np.float64).reshape(camera.height, camera.width)

    def close(self) -> None:
        if self.client.connected():
            self.client.disconnect()
