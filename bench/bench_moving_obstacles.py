"""A moving obstacle's own path, in-process: the crossing demo (a robot going down a corridor
while a door slides across it) resampled to many frames.

- the path check (``path_validity``: every frame, the robot against the walls and the door
  where its own path has it, the bodies of every colliding pair named), beside the same check
  with the door standing still, open, as a static obstacle (the scene without a moving one);
- the validity alone (``check_batch`` without names), door moving and still, beside a raw
  python-fcl loop over the
  frames (``setTransform`` of Transforms built before timing, then ``collide`` of the robot
  with each wall and the door until one hits): the library's floor;
- the frames buffer's poses (``path_poses``: every body at every frame), door moving vs still.

Run: ``.venv/bin/python bench/bench_moving_obstacles.py [--frames T] [--runs N]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import fcl
import numpy as np

from vizmo.collision import CollisionWorld, check_batch
from vizmo.collision.geometry import bvh_model
from vizmo.demo.scenes import crossing
from vizmo.model import Environment, Path
from vizmo.scene import obstacle_frames, path_poses, path_validity

DOOR = 2
"""The door's obstacle index."""


def interleaved_ms(runs: int, **candidates: Callable[[], object]) -> dict[str, float]:
    """Median ms of each candidate, run in turn (one of each per round), so that the noise of
    a busy machine falls on all alike."""
    times: dict[str, list[float]] = {name: [] for name in candidates}
    for _ in range(runs):
        for name, run in candidates.items():
            began = time.perf_counter()
            run()
            times[name].append((time.perf_counter() - began) * 1000)
    return {name: statistics.median(t) for name, t in times.items()}


def resampled(path: Path, frames: int) -> Path:
    """The path's robot and door sequences linearly resampled to ``frames`` frames."""
    t = np.linspace(0, 1, frames)

    def resample(configs: np.ndarray) -> np.ndarray:
        s = np.linspace(0, 1, len(configs))
        return np.stack([np.interp(t, s, column) for column in configs.T], axis=1)

    return Path(
        configs={r: resample(c) for r, c in path.configs.items()},
        obstacles={k: resample(c) for k, c in path.obstacles.items()},
    )


def still_door(environment: Environment) -> Environment:
    """The environment with the door a static obstacle where it stands at rest."""
    multibodies = list(environment.multibodies)
    row = environment.obstacle_indices[DOOR]
    door = multibodies[row]
    body = door.bodies[0].model_copy(update={"base_type": None, "base_motion": None})
    multibodies[row] = door.model_copy(update={"moving": False, "bodies": [body]})
    return environment.model_copy(update={"multibodies": multibodies})


def raw_loop(environment: Environment, path: Path) -> Callable[[], int]:
    """The raw python-fcl check of every frame: robot vs each wall and the door, poses and
    Transforms made before timing."""
    poses = path_poses(environment, path)  # (T, B, 7): body 0 the robot, then walls, door
    objects = [
        fcl.CollisionObject(
            bvh_model(environment.meshes[b.mesh].vertices, environment.meshes[b.mesh].faces)
        )
        for m in environment.multibodies
        for b in m.bodies
    ]

    def transform(pose: np.ndarray) -> fcl.Transform:
        x, y, z, qx, qy, qz, qw = pose.tolist()
        return fcl.Transform(np.array([qw, qx, qy, qz]), np.array([x, y, z]))

    walls = [1, 2]
    for w in walls:
        objects[w].setTransform(transform(poses[0, w]))
    robot_at = [transform(p) for p in poses[:, 0]]
    door_at = [transform(p) for p in poses[:, 3]]
    request = fcl.CollisionRequest()

    def run() -> int:
        hits = 0
        robot, door = objects[0], objects[3]
        for at_robot, at_door in zip(robot_at, door_at, strict=True):
            robot.setTransform(at_robot)
            door.setTransform(at_door)
            hit = any(
                fcl.collide(robot, objects[w], request, fcl.CollisionResult()) > 0 for w in walls
            )
            hits += hit or fcl.collide(robot, door, request, fcl.CollisionResult()) > 0
        return hits

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20_000)
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    demo = crossing()
    assert demo.path is not None
    path = resampled(demo.path, args.frames)
    environment = demo.environment
    world = CollisionWorld(environment)
    still_env = still_door(environment)
    still_world = CollisionWorld(still_env)
    robot_only = Path(configs=path.configs)

    checked = path_validity(world, path)
    raw = raw_loop(environment, path)
    assert raw() == checked.invalid, (raw(), checked.invalid)
    moving_configs = {0: path.configs[0]}
    obstacles = obstacle_frames(path)
    ms = interleaved_ms(
        args.runs,
        moving=lambda: path_validity(world, path),
        still=lambda: path_validity(still_world, robot_only),
        validity=lambda: check_batch(world, moving_configs, obstacles, names=False),
        validity_still=lambda: check_batch(still_world, moving_configs, names=False),
        raw=raw,
        poses=lambda: path_poses(environment, path),
        poses_still=lambda: path_poses(still_env, robot_only),
    )
    print(f"{args.frames:,} frames ({checked.invalid:,} colliding), median ms of {args.runs} runs")
    print(
        f"  path check: door moving {ms['moving']:.0f} ms (its colliding frames' pairs "
        f"named), door still {ms['still']:.0f} ms (none collide)"
    )
    print(
        f"  validity alone: door moving {ms['validity']:.0f} ms, still "
        f"{ms['validity_still']:.0f} ms ({ms['validity'] / ms['validity_still']:.2f}x); raw fcl "
        f"loop {ms['raw']:.0f} ms (ours {ms['validity'] / ms['raw']:.2f}x the raw loop's time)"
    )
    print(
        f"  frames buffer poses: door moving {ms['poses']:.1f} ms, still "
        f"{ms['poses_still']:.1f} ms ({ms['poses'] / ms['poses_still']:.2f}x)"
    )


if __name__ == "__main__":
    main()
