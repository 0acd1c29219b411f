"""Per-check cost of the planner's state check against raw python-fcl ``collide`` on the same
poses, on bench_planning.py's problem (an L robot of 256 triangles, a closed world of ~3,600).

Two sets of poses: ``planning``, the states an RRTConnect run checked (its samples and the
points of its motions: the distribution a planner asks about), and ``uniform``, poses drawn
uniformly in the bounds. Cases, per check:

- ``raw, prebuilt``: ``setTransform`` of a Transform built before timing, then ``collide``
  (fcl alone: the floor);
- ``raw, pose set``: ``setQuatRotation`` and ``setTranslation`` from the pose's values, then
  ``collide``: the least any check of a state (values, not Transforms) pays;
- ``pose_check``: ``StateChecker.pose_check`` with position and quaternion: boundary, fcl,
  containment;
- ``Validity.state``: the planner's callback (:class:`vizmo.planning.validity.Validity`) on
  OMPL SE(3) states: reading the state, then ``pose_check``;
- ``valid``: ``StateChecker.valid`` with the Euler configuration;
- ``check_batch, one``: ``check_batch`` called per configuration, timed on a tenth of the
  poses;
- ``check_batch, all``: one ``check_batch`` call for every pose.

Medians of interleaved repetitions. Target (issue 4): a check inside a planning run at most
1.3x raw ``fcl.collide``.

Run: ``.venv/bin/python bench/bench_planning_checks.py``
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Any

import fcl
import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
from bench_planning import rigid_problem

from vizmo.collision import CollisionWorld, check_batch
from vizmo.collision.single import StateChecker
from vizmo.kinematics.rotations import quaternion_to_euler
from vizmo.model import Environment, Mesh
from vizmo.model.arrays import FloatArray
from vizmo.planning import run
from vizmo.planning.request import PlanRequest
from vizmo.planning.space import PlanningSpace
from vizmo.planning.validity import RigidMotions, Validity

REPEATS = 9
POSES = 20_000


def planning_poses(count: int) -> FloatArray:
    """(count, 7) x y z qw qx qy qz of the states RRTConnect checked on the problem (by
    pose: its states and the points of its motions)."""
    environment, queries = rigid_problem()
    seen: list[tuple[float, ...]] = []

    class Recording(Validity):
        def __init__(self, *args: Any) -> None:
            super().__init__(*args)
            assert self.rigid is not None
            inner = self.rigid.pose

            def pose(position: tuple[float, float, float], turn: tuple[float, ...]) -> bool:
                seen.append((*position, *turn))
                return inner(position, turn)  # type: ignore[arg-type]

            self.rigid = RigidMotions(self.space.components[0], pose, self.resolution)
            self.state = self.rigid.check_state

    seed = 1
    before = Validity
    setattr(run, "Validity", Recording)  # noqa: B010 (the one name plan_request looks up)
    try:
        while len(seen) < count:
            request = PlanRequest(planner="RRTConnect", time_limit=30.0, seed=seed, simplify=False)
            run.plan_request(environment, queries, request)
            seed += 1
    finally:
        setattr(run, "Validity", before)  # noqa: B010
    return np.array(seen[:count])


def uniform_poses(space: PlanningSpace, count: int) -> FloatArray:
    reals = space.sample_uniform(np.random.default_rng(7), count)
    return np.concatenate([reals[:, :3], reals[:, 6:7], reals[:, 3:6]], axis=1)


def measure(name: str, poses: FloatArray, world: CollisionWorld, space: PlanningSpace) -> None:
    checker = StateChecker(world)
    pose_check = checker.pose_check(0)
    assert pose_check is not None
    positions = [tuple(p) for p in poses[:, :3].tolist()]
    turns = [tuple(q) for q in poses[:, 3:].tolist()]
    configs = np.concatenate([poses[:, :3], quaternion_to_euler(poses[:, 3:])], axis=1)
    rows = [c for c in configs]
    robot = world.robots[0].objects[0]
    obstacles = world.static.merged
    prebuilt = [fcl.Transform(q, t) for q, t in zip(poses[:, 3:], poses[:, :3], strict=True)]
    request = fcl.CollisionRequest()
    tenth = max(1, len(poses) // 10)

    def raw_prebuilt() -> int:
        hits = 0
        for transform in prebuilt:
            robot.setTransform(transform)
            hits += fcl.collide(robot, obstacles, request, fcl.CollisionResult()) > 0
        return hits

    def raw_values() -> int:
        hits = 0
        translation = np.zeros(3)
        for (x, y, z), q in zip(positions, turns, strict=True):
            robot.setQuatRotation(q)
            translation[0], translation[1], translation[2] = x, y, z
            robot.setTranslation(translation)
            hits += fcl.collide(robot, obstacles, request, fcl.CollisionResult()) > 0
        return hits

    def by_pose() -> int:
        return sum(not pose_check(p, q) for p, q in zip(positions, turns, strict=True))

    def by_config() -> int:
        return sum(not checker.valid({0: q}) for q in rows)

    states = space.new_states(np.concatenate([poses[:, :3], poses[:, 4:], poses[:, 3:4]], axis=1))
    callback = Validity(space, world, PlanRequest().resolution).state

    def by_state() -> int:
        return sum(not callback(state) for state in states)

    def batch_one() -> int:
        return sum(not check_batch(world, {0: q}, names=False).valid[0] for q in rows[:tenth])

    def batch_all() -> int:
        return int((~check_batch(world, {0: configs}, names=False).valid).sum())

    cases: dict[str, tuple[Callable[[], int], int]] = {
        "raw, prebuilt": (raw_prebuilt, len(poses)),
        "raw, pose set": (raw_values, len(poses)),
        "pose_check": (by_pose, len(poses)),
        "Validity.state": (by_state, len(poses)),
        "valid": (by_config, len(poses)),
        "check_batch, one": (batch_one, tenth),
        "check_batch, all": (batch_all, len(poses)),
    }
    by_pose()  # first visits of the containment cells, outside the timing
    times: dict[str, list[float]] = {case: [] for case in cases}
    counts: dict[str, int] = {}
    for _ in range(REPEATS):
        for case, (function, _) in cases.items():
            began = time.perf_counter()
            counts[case] = function()
            times[case].append(time.perf_counter() - began)
    per_check = {
        case: statistics.median(times[case]) / count * 1e6 for case, (_, count) in cases.items()
    }
    print(f"\n{name} poses: {len(poses)}")
    for case, (_, count) in cases.items():
        share = counts[case] / count
        print(f"  {case:22s} {per_check[case]:8.2f} us/check   rejected {share:6.1%}")
    base = per_check["raw, prebuilt"]
    for case in ("pose_check", "Validity.state", "valid", "check_batch, one", "check_batch, all"):
        print(f"  ratio {case} / raw, prebuilt: {per_check[case] / base:6.2f}x")
    for case in ("pose_check", "Validity.state"):
        ratio = per_check[case] / per_check["raw, pose set"]
        print(f"  ratio {case} / raw, pose set: {ratio:6.2f}x")
    agree = checker.valid_many({0: configs}) == check_batch(world, {0: configs}, names=False).valid
    print(f"  StateChecker agrees with check_batch on {agree.mean():.2%} of the poses")


def opened(mesh: Mesh) -> Mesh:
    """The mesh less the first triangle of each connected part: open, so nothing is inside."""
    faces = np.asarray(mesh.faces)
    links = np.concatenate([faces[:, :2], faces[:, 1:]])
    size = len(mesh.vertices)
    graph = scipy.sparse.coo_matrix((np.ones(len(links)), (links[:, 0], links[:, 1])), (size, size))
    _, labels = scipy.sparse.csgraph.connected_components(graph, directed=False)
    _, first = np.unique(labels[faces[:, 0]], return_index=True)
    keep = np.ones(len(faces), dtype=bool)
    keep[first] = False
    return Mesh(vertices=mesh.vertices, faces=faces[keep])


def pose_against_raw(poses: FloatArray, environment: Environment) -> tuple[float, float]:
    """(raw loop, pose_check) medians in us per check on ``environment``."""
    world = CollisionWorld(environment)
    check = StateChecker(world).pose_check(0)
    assert check is not None
    positions = [(p[0], p[1], p[2]) for p in poses[:, :3].tolist()]
    turns = [(q[0], q[1], q[2], q[3]) for q in poses[:, 3:].tolist()]
    robot, obstacles = world.robots[0].objects[0], world.static.merged
    prebuilt = [fcl.Transform(q, t) for q, t in zip(poses[:, 3:], poses[:, :3], strict=True)]
    request = fcl.CollisionRequest()

    def raw() -> None:
        for transform in prebuilt:
            robot.setTransform(transform)
            fcl.collide(robot, obstacles, request, fcl.CollisionResult())

    def ours() -> None:
        for position, turn in zip(positions, turns, strict=True):
            check(position, turn)

    ours()  # warm
    times: dict[str, list[float]] = {"raw": [], "ours": []}
    for _ in range(REPEATS):
        for case, function in (("raw", raw), ("ours", ours)):
            began = time.perf_counter()
            function()
            times[case].append(time.perf_counter() - began)
    base, mine = (statistics.median(times[c]) / len(poses) * 1e6 for c in ("raw", "ours"))
    return base, mine


def split_costs(poses: FloatArray, environment: Environment) -> None:
    """pose_check against the raw loop as the rules are taken away: open meshes (no
    containment), then no boundary either (fcl and the call alone)."""
    open_meshes = {name: opened(mesh) for name, mesh in environment.meshes.items()}
    variants = {
        "closed meshes, boundary (the problem)": environment,
        "open meshes, boundary": environment.model_copy(update={"meshes": open_meshes}),
        "open meshes, no boundary": environment.model_copy(
            update={"meshes": open_meshes, "boundary": None}
        ),
    }
    print("\nwhere the time goes (planning poses): pose_check / raw, prebuilt")
    for name, variant in variants.items():
        base, mine = pose_against_raw(poses, variant)
        print(f"  {name:38s} raw {base:6.2f} us  ours {mine:6.2f} us  ratio {mine / base:5.2f}x")


def main() -> None:
    environment, _ = rigid_problem()
    world = CollisionWorld(environment)
    space = PlanningSpace(environment, world.scene_bounds())
    print(
        f"robot {len(environment.meshes['robot'].faces)} triangles, world "
        f"{len(environment.meshes['world'].faces)} triangles (closed: containment is tested)"
    )
    planning = planning_poses(POSES)
    measure("planning", planning, world, space)
    measure("uniform", uniform_poses(space, POSES), world, space)
    split_costs(planning, environment)


if __name__ == "__main__":
    main()
