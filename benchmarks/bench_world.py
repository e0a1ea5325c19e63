"""Speed of the Panda world: idle physics, one exploratory push, one DMP exploitation, camera frames.

Run: ``.venv/bin/python benchmarks/bench_world.py``. The world is driven through its channels with 20 ms ticks, as
the architecture would drive it (sense -> actuate -> advance), with synthetic motor peaks.
"""

from __future__ import annotations

import time

import numpy as np

from sim.channels import gauss2d
from sim.config import world_config
from sim.panda import PandaWorld, make_world
from sim.perception import CameraPerception
from sim.scene import PandaScene

TICK_MS = 20.0


def tick(world: PandaWorld, **commands: np.ndarray) -> dict[str, np.ndarray]:
    sensors = world.sense()
    world.actuate({"motor_command": np.zeros((100, 100)), **commands})
    world.advance(TICK_MS)
    return sensors


def motor_peak(world: PandaWorld, x: float, y: float) -> np.ndarray:
    row, col = world.config.workspace.cell(x, y)
    return gauss2d((100, 100), round(row), round(col))


def run_action(world: PandaWorld, **standing: np.ndarray) -> float:
    """Tick until the running action has ended; returns the simulated seconds it took."""
    ticks, started = 0, False
    while True:
        moving = float(tick(world, **standing)["ee_moving"])
        started = started or moving == 1.0
        ticks += started
        if started and moving == 0.0:
            return ticks * TICK_MS / 1000.0


def push(world: PandaWorld) -> tuple[float, float]:
    """One exploratory push of the cube along +x; (simulated s, wall s) from the first pose command."""
    explore = {"explore": np.array(1.0), "exploit": np.array(0.0)}
    start = time.perf_counter()
    for pose in ((0.37, 0.0), (0.49, 0.0)):
        tick(world, motor_command=motor_peak(world, *pose), **explore)
        tick(world, **explore)
    simulated = run_action(world, **explore) + 4 * TICK_MS / 1000.0
    return simulated, time.perf_counter() - start


def exploit(world: PandaWorld) -> tuple[float, float]:
    cube_x, cube_y = world.object_poses()["cube"][:2]
    dmp = np.zeros(20)
    dmp[0] = 1.0
    standing = {"explore": np.array(0.0), "exploit": np.array(1.0), "dmp_neurons": dmp,
                "current_goal": gauss2d((100, 100), 37, 24)}
    start = time.perf_counter()
    tick(world, motor_command=motor_peak(world, cube_x + 0.04, cube_y), **standing)
    simulated = run_action(world, **standing) + TICK_MS / 1000.0
    return simulated, time.perf_counter() - start


def report(label: str, simulated: float, wall: float) -> None:
    print(f"{label:<52} {simulated:6.2f} s simulated in {wall:6.3f} s wall  ({simulated / wall:5.1f}x real time)")


def main() -> None:
    config = world_config(objects=["cube"])
    scene = PandaScene(config)
    scene.build({"cube": (0.45, 0.0)})
    steps = 5000
    start = time.perf_counter()
    for _ in range(steps):
        scene.step()
    idle = steps / (time.perf_counter() - start)
    label = "physics steps/s, arm holding its home pose"
    print(f"{label:<52} {idle:9.0f}  ({idle / config.physics_hz:.0f}x real time)")
    scene.close()

    labels = ("first push in the process (torch's lazy imports)", "exploratory push (first command .. action_end)")
    for label in labels:
        world = make_world(objects=["cube"])
        world.reset(0)
        report(label, *push(world))
    report("DMP exploitation (command .. action_end)", *exploit(world))
    world.close()

    for width, height in ((1280, 720), (640, 360)):
        config = world_config(camera={"width": width, "height": height})
        scene = PandaScene(config)
        scene.build({spec.name: spec.spawn_xy for spec in config.objects})
        camera = CameraPerception(scene, config.camera, config.visible_box)
        frames = 3
        start = time.perf_counter()
        for _ in range(frames):
            scene.render(config.camera)
        render = (time.perf_counter() - start) / frames
        start = time.perf_counter()
        for _ in range(frames):
            camera.perceive()
        perceive = (time.perf_counter() - start) / frames
        print(f"camera {width}x{height}: TinyRenderer frame {render * 1000:6.0f} ms, frame + colour tracking "
              f"{perceive * 1000:6.0f} ms")
        scene.close()


if __name__ == "__main__":
    main()
