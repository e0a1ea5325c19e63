"""Configuration of the Panda push world: objects, table, motion, clocks, perception, learning.

All positions are metres in the **robot frame**, which is also the PyBullet world frame of the scene: the origin is
the Panda's base, on the table top (so ``z = 0`` is the table surface), ``x`` points away from the robot and ``y``
to its left. Times are milliseconds of simulated time unless a name says otherwise.

The defaults reproduce the paper's setup (``/work/shared/paper/curiosity-paper.tex``, "Experimental setup") and its
Gazebo plugins (``Gazebo/sim{cube,cylinder,ball}``): object geometry, mass, friction, colour codes and respawn rules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, is_dataclass, replace
from typing import Any, Literal, Mapping

Shape = Literal["box", "cylinder", "sphere"]
PerceptionMode = Literal["ground_truth", "camera"]
ForcingApproximation = Literal["rbf", "linear"]


@dataclass(frozen=True)
class Box2D:
    """An axis-aligned rectangle of the table plane, bounds inclusive."""

    x_range: tuple[float, float]
    y_range: tuple[float, float]

    def contains(self, x: float, y: float) -> bool:
        return self.x_range[0] <= x <= self.x_range[1] and self.y_range[0] <= y <= self.y_range[1]


@dataclass(frozen=True)
class RespawnRule:
    """When an object counts as out of reach and where it comes back (the paper's Gazebo model plugins).

    An object is out of reach when its centre leaves ``reach`` or falls below ``min_z`` (off the table). If
    ``after_action_only`` it is put back only while the end-of-action signal is on (cube and cylinder plugins:
    ``end_action && activate_placement``); otherwise at any time (ball plugin).
    """

    reach: Box2D
    respawn_xy: tuple[float, float]
    after_action_only: bool
    min_z: float = -0.1

    def out_of_reach(self, x: float, y: float, z: float) -> bool:
        return z < self.min_z or not self.reach.contains(x, y)


@dataclass(frozen=True)
class ObjectSpec:
    """One pushable object.

    ``dimensions``: box ``(edge,)``, cylinder ``(radius, height)``, sphere ``(radius,)``. ``lateral_friction`` is
    the paper's ODE mu; Bullet multiplies the two bodies' coefficients and the table's is 1.0, so the object-table
    friction equals it. ``colour_code`` is the object's position on the colour axis (0..100) of the fields.
    """

    name: str
    shape: Shape
    dimensions: tuple[float, ...]
    mass: float
    lateral_friction: float
    rgba: tuple[float, float, float, float]
    colour_code: float
    spawn_xy: tuple[float, float]
    respawn: RespawnRule
    rolling_friction: float = 0.0
    spinning_friction: float = 0.0

    def __post_init__(self) -> None:
        expected = {"box": 1, "cylinder": 2, "sphere": 1}[self.shape]
        if len(self.dimensions) != expected:
            raise ValueError(
                f"object {self.name!r}: a {self.shape} takes {expected} dimension(s), got {self.dimensions}"
            )

    @property
    def height(self) -> float:
        """Height of the object standing on the table (its centre is at half of it)."""
        if self.shape == "box":
            return self.dimensions[0]
        if self.shape == "cylinder":
            return self.dimensions[1]
        return 2.0 * self.dimensions[0]


# The cube and cylinder plugins respawn outside x in [0.25, 0.6], |y| <= 0.25; the ball plugin outside the visible box.
_NEAR_REACH = Box2D((0.25, 0.6), (-0.25, 0.25))
_BALL_REACH = Box2D((0.15, 0.7), (-0.35, 0.35))

PAPER_OBJECTS: tuple[ObjectSpec, ...] = (
    ObjectSpec(
        name="cube", shape="box", dimensions=(0.05,), mass=0.5, lateral_friction=0.2,
        rgba=(0.0, 0.0, 1.0, 1.0), colour_code=24.0, spawn_xy=(0.45, 0.0),
        respawn=RespawnRule(_NEAR_REACH, respawn_xy=(0.40, 0.0), after_action_only=True),
    ),
    ObjectSpec(
        name="cylinder", shape="cylinder", dimensions=(0.04, 0.04), mass=0.7, lateral_friction=0.4,
        rgba=(1.0, 1.0, 0.4, 1.0), colour_code=55.0, spawn_xy=(0.45, -0.2),
        respawn=RespawnRule(_NEAR_REACH, respawn_xy=(0.45, -0.15), after_action_only=True),
    ),
    ObjectSpec(
        name="ball", shape="sphere", dimensions=(0.03,), mass=0.05, lateral_friction=0.25,
        rgba=(0.8, 0.0, 0.0, 1.0), colour_code=80.0, spawn_xy=(0.45, 0.2),
        respawn=RespawnRule(_BALL_REACH, respawn_xy=(0.40, 0.0), after_action_only=False),
        rolling_friction=0.001, spinning_friction=0.001,
    ),
)
"""The paper's blue cube, yellow cylinder and red ball (``Gazebo/sim*/model.sdf``)."""


@dataclass(frozen=True)
class WorkspaceMapping:
    """Workspace <-> 2-D field cells, as the paper's PosToField / MotorTwoDim plugins.

    ``col = cols * (x - x_lower) / (x_upper - x_lower)`` and ``row = rows * (y - y_lower) / (y_upper - y_lower)``;
    with the defaults ``y_lower = +0.35`` so row 0 is the robot's left edge (``y = +0.35``) and row 100 its right.
    """

    x_lower: float = 0.15
    x_upper: float = 0.75
    y_lower: float = 0.35
    y_upper: float = -0.35
    rows: int = 100
    cols: int = 100

    def cell(self, x: float, y: float) -> tuple[float, float]:
        """Continuous (row, col) of a workspace point."""
        col = self.cols * (x - self.x_lower) / (self.x_upper - self.x_lower)
        row = self.rows * (y - self.y_lower) / (self.y_upper - self.y_lower)
        return row, col

    def point(self, row: float, col: float) -> tuple[float, float]:
        """Workspace (x, y) of a (row, col) cell: the MotorTwoDim mapping."""
        x = self.x_lower + (self.x_upper - self.x_lower) * col / self.cols
        y = self.y_lower + (self.y_upper - self.y_lower) * row / self.rows
        return x, y


@dataclass(frozen=True)
class CameraConfig:
    """The virtual camera of ``perception="camera"``: pinhole, rendered with Bullet's CPU TinyRenderer.

    The default hovers over the far end of the table, looking down at 47 degrees onto the workspace, so the arm at
    its home pose never hides an object (the paper's "polygon hovering over the table").
    """

    eye: tuple[float, float, float] = (1.15, 0.0, 0.75)
    target: tuple[float, float, float] = (0.45, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    fov_deg: float = 50.0
    width: int = 1280
    height: int = 720
    near: float = 0.1
    far: float = 3.0
    min_pixels: int = 30
    """Fewer matching pixels than this and the object counts as not seen."""
    hue_tolerance_deg: float = 25.0
    min_saturation: float = 0.45
    min_value: float = 0.12
    top_layer: float = 0.003
    """Only pixels within this height (m) of a blob's highest point locate it (see ``sim.perception``)."""


@dataclass(frozen=True)
class MotionConfig:
    """The arm: where it rests, how high it pushes, how fast, how it is servoed."""

    home: tuple[float, float, float] = (0.3, 0.0, 0.3)
    """Resting end-effector position (the paper's MoveIt home pose (0.3, 0, 0.3))."""
    push_height: float = 0.01
    """End-effector (``panda_grasptarget``) height above the table during a push (the paper: 1 cm)."""
    safe_height: float = 0.25
    """Height of the approach and of the lift after a push."""
    push_speed: float = 0.15
    """Speed of the straight push stroke, m/s."""
    move_speed: float = 0.3
    """Speed of the approach, descent, lift and return, m/s."""
    reach_tolerance: float = 0.005
    """A Cartesian segment ends once its target is reached and the measured end effector is this close, m."""
    joint_tolerance: float = 0.002
    """The joint-space homing ends once every joint is this close to the home configuration, rad."""
    segment_timeout_ms: float = 1500.0
    """A segment that cannot reach its tolerance ends this long after its nominal duration."""
    position_gain: float = 0.1
    arm_forces: tuple[float, ...] = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
    finger_force: float = 20.0
    finger_friction: float = 1.0
    ik_iterations: int = 30
    """Null-space IK iterations a call may take. Seeded from the arm's current joints (a servo target 1/60 s
    ahead), 30 reach the accuracy of 100 (FK error along a push path: mean 2.42 vs 2.40 mm, max 3.3 vs 3.1 mm,
    measured; the null space's pull, not the iterations, sets it) in 0.17 instead of 0.54 ms; from the home
    pose to a far target 100 are needed (50: 11 mm)."""
    ik_residual: float = 1e-5


@dataclass(frozen=True)
class ModelConfig:
    """Forward / inverse models of one goal (see ``sim.models``)."""

    hidden_layers: int = 1
    """The paper's text has one hidden layer; its code (``skills_direction.py``) two."""
    forward_hidden: int = 6
    inverse_hidden: int = 4
    learning_rate: float = 5e-3
    memory_size: int = 20
    init_seed: int = 12
    """The torch seed of every new model pair (the paper's code: 12 for all)."""
    init_per_run: bool = False
    """Seed each new pair from (run seed, goal index) instead, so that runs differ in their models' initial weights,
    which set each goal's first errors (the paper's section "Time-course of learning progress between objects": "The
    initialization of the forward model weights determines the first error during goal discovery")."""
    boost_low_first_error: bool = True
    """The paper's code adds ``low_error_boost`` to a brand-new model's first error when it is below the threshold."""
    low_error_threshold: float = 0.15
    low_error_boost: float = 0.4
    x_range: tuple[float, float] = (0.18, 0.67)
    y_range: tuple[float, float] = (-0.35, 0.35)


@dataclass(frozen=True)
class DMPConfig:
    """Dynamic movement primitives (see ``sim.dmp``)."""

    stiffness: float = 100.0
    damping: float = 20.0
    phase_decay: float = math.log(100.0)
    """alpha, so that the phase s falls to 0.01 at t = tau."""
    forcing: ForcingApproximation = "rbf"
    n_basis: int = 30
    ridge: float = 1e-8
    tau_factor: float = 2.0
    """Generation runs at ``tau = tau_factor * tau_demo`` (the paper: twice the demonstration)."""
    integration_dt: float = 0.001
    goal_tolerance: float = 0.001
    max_duration_factor: float = 3.0


@dataclass(frozen=True)
class LearningConfig:
    """The paper's skills node: which goals are new, how many can be learned, how models train."""

    max_goals: int = 20
    """One DMP (and one model pair) per goal; the architecture has 20 DMP neurons."""
    match_tolerance: float = 3.0
    """A goal is known when a learned goal lies within this many cells on both the goal and the object axis."""
    exploit_tolerance: float = 5.0
    """An exploitation trains the nearest learned goal within this many cells of the architecture's current-goal
    peak. Wider than ``match_tolerance``: two goals 4–8 cells apart are two goals for the world but one merged peak,
    midway, in the architecture's goal fields (σ 3), which then designates neither within 3 cells, so every exploit
    pose was rejected and the LC stayed phasic with the arm at rest (measured: seed 3, cube, baseline; goals at 33.9
    and 40.0, peak at 37). See docs/architecture.md §5."""
    motion_threshold: float = 0.02
    """An object moved when |dx| or |dy| exceeds this (m), as perception_system.py."""
    models: ModelConfig = field(default_factory=ModelConfig)
    dmp: DMPConfig = field(default_factory=DMPConfig)


@dataclass(frozen=True)
class WorldConfig:
    """Everything the Panda world needs. ``make_world(**options)`` builds one from keyword overrides."""

    objects: tuple[ObjectSpec, ...] = PAPER_OBJECTS
    introductions: tuple[tuple[float, str], ...] = ()
    """``(time_ms, object_name)``: the named objects start off the table and are put on it at that time (or, if the
    arm is busy then, as soon as the action ends). Objects not named are on the table from the start."""
    spawn_jitter: float = 0.0
    """Uniform jitter (m, each axis) of spawn positions, drawn from the reset seed."""
    physics_hz: int = 240
    control_hz: int = 60
    demo_hz: int = 20
    """End-effector trajectory sampling for DMP demonstrations (the paper: 20 Hz)."""
    table_position: tuple[float, float, float] = (0.6, 0.0, -0.625)
    """Base of ``table/table.urdf`` (its top is 0.625 above its base, i.e. at z = 0; back edge at x = -0.15)."""
    visible_box: Box2D = Box2D((0.15, 0.7), (-0.35, 0.35))
    """An object inside this box is visible (perception_system.py / the model plugins)."""
    workspace: WorkspaceMapping = field(default_factory=WorkspaceMapping)
    motion: MotionConfig = field(default_factory=MotionConfig)
    perception: PerceptionMode = "ground_truth"
    camera: CameraConfig = field(default_factory=CameraConfig)
    accumulate_seen: bool = True
    """``visible_objects`` keeps every object ever seen (the RosScene plugin) instead of only the visible ones."""
    learning: LearningConfig = field(default_factory=LearningConfig)
    goal_hold_ms: float = 2000.0
    end_of_action_ms: float = 1000.0
    error_pulse_ms: float = 1000.0
    dmp_pulse_ms: float = 1000.0
    error_lead_ms: float = 250.0
    """The error is computed when the arm is back home, this long before end-of-action is signalled."""
    gui: bool = False
    sleep_at_rest: bool = True
    """Skip the physics steps while the world is at rest: no action running or requested, every object's speed
    below ``rest_speed`` (m/s) and spin below ``rest_spin`` (rad/s), the arm's joints below ``rest_spin``, for
    ``rest_ms`` in a row. Bullet deactivates resting bodies the same way; an action, an introduction or a respawn
    wakes the world. Off: every physics step runs (slower; objects keep settling by micrometres)."""
    rest_speed: float = 0.002
    rest_spin: float = 0.02
    rest_ms: float = 1000.0
    fixed_goals: tuple[str, ...] = ()
    """The paper's fixed-goal protocol (``sim.fixed_goals``): directions among up, left, right, down, scripted as the
    first exploratory pushes of each object until each is a goal; then discovery is off."""

    def __post_init__(self) -> None:
        names = [spec.name for spec in self.objects]
        if len(set(names)) != len(names):
            raise ValueError(f"object names must be unique, got {names}")
        for time_ms, name in self.introductions:
            if name not in names:
                raise ValueError(f"introduction of unknown object {name!r} at {time_ms} ms; objects are {names}")
        if self.physics_hz % self.control_hz or self.physics_hz % self.demo_hz:
            raise ValueError(
                f"physics_hz ({self.physics_hz}) must be a multiple of control_hz ({self.control_hz}) and demo_hz "
                f"({self.demo_hz})"
            )
        if (self.physics_hz // self.demo_hz) % (self.physics_hz // self.control_hz):
            raise ValueError("the demo sampling period must be a whole number of control periods")
        check_fixed_goal_names(self.fixed_goals)
        if self.perception not in ("ground_truth", "camera"):
            raise ValueError(f"perception must be 'ground_truth' or 'camera', got {self.perception!r}")


def check_fixed_goal_names(names: tuple[str, ...]) -> None:
    unknown = [n for n in names if n not in ("up", "down", "left", "right")]
    if unknown or len(set(names)) != len(names):
        raise ValueError(f"fixed_goals: give distinct directions among up, down, left, right; got {list(names)}")


def paper_object(name: str) -> ObjectSpec:
    """One of the paper's objects by name ("cube", "cylinder", "ball")."""
    for spec in PAPER_OBJECTS:
        if spec.name == name:
            return spec
    raise KeyError(f"no paper object {name!r}; they are {[spec.name for spec in PAPER_OBJECTS]}")


def _coerce(current: Any, value: Any, where: str) -> Any:
    """Turn a plain (YAML-like) override into the type of the field it replaces."""
    if is_dataclass(current) and isinstance(value, Mapping):
        return _override(current, value, where)
    if isinstance(current, tuple) and isinstance(value, list):
        return tuple(value)
    return value


def _override(base: Any, options: Mapping[str, Any], where: str) -> Any:
    known = {f.name for f in fields(base)}
    unknown = sorted(set(options) - known)
    if unknown:
        raise TypeError(f"unknown {where} option(s) {unknown}; known: {sorted(known)}")
    return replace(base, **{k: _coerce(getattr(base, k), v, f"{where}.{k}") for k, v in options.items()})


def world_config(**options: Any) -> WorldConfig:
    """A ``WorldConfig`` from keyword overrides; nested configs accept dicts, tuples accept lists.

    ``objects`` may list paper object names (``objects=["cube", "ball"]``) or ``ObjectSpec``s;
    ``introductions`` a sequence of ``(time_ms, name)`` pairs.
    """
    options = dict(options)
    if "objects" in options:
        options["objects"] = tuple(
            paper_object(item) if isinstance(item, str) else item for item in options["objects"]
        )
    if "introductions" in options:
        options["introductions"] = tuple((float(t), str(name)) for t, name in options["introductions"])
    if "visible_box" in options and isinstance(options["visible_box"], Mapping):
        box = options["visible_box"]
        options["visible_box"] = Box2D(tuple(box["x_range"]), tuple(box["y_range"]))
    return _override(WorldConfig(), options, "world")


def objects_present_at_start(config: WorldConfig) -> tuple[str, ...]:
    introduced = {name for _, name in config.introductions}
    return tuple(spec.name for spec in config.objects if spec.name not in introduced)
