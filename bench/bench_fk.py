"""Forward kinematics of a whole path at once vs a per-frame Python loop.

A 20-link robot (free volumetric base, 19 revolute joints with twisted DH frames) along a
1000-frame path. Both sides run the same math (``KinematicTree.transforms``): the vectorized
side once on the (1000, D) array, the loop once per frame on a (1, D) row. Medians of
interleaved repetitions.

Run: ``.venv/bin/python bench/bench_fk.py``
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from vizmo.kinematics.forward import KinematicTree
from vizmo.model import Body, DHParams, Joint, MultiBody, Transform

LINKS = 20
FRAMES = 1000
REPEATS = 7


def snake() -> MultiBody:
    bodies = [Body(mesh="link", base_type="volumetric", base_motion="rotational")]
    bodies += [Body(mesh="link", base_type="joint") for _ in range(LINKS - 1)]
    joints = [
        Joint(
            parent=i,
            child=i + 1,
            kind="revolute",
            limits=[(-np.pi / 2, np.pi / 2)],
            to_dh=Transform(position=(0.5, 0.0, 0.0)),
            dh=DHParams(alpha=np.pi / 2 if i % 2 else 0.0, a=0.1),
            to_child=Transform(position=(0.5, 0.0, 0.0)),
        )
        for i in range(LINKS - 1)
    ]
    return MultiBody(kind="active", bodies=bodies, joints=joints)


def main() -> None:
    tree = KinematicTree(snake())
    rng = np.random.default_rng(1)
    waypoints = rng.uniform(-1.0, 1.0, (5, tree.size))
    t = np.linspace(0, len(waypoints) - 1, FRAMES)
    path = np.stack([np.interp(t, np.arange(len(waypoints)), w) for w in waypoints.T], axis=1)

    vectorized, loop = [], []
    for _ in range(REPEATS):
        start = time.perf_counter()
        batch = tree.transforms(path)
        vectorized.append(time.perf_counter() - start)
        start = time.perf_counter()
        frames = [tree.transforms(path[i : i + 1]) for i in range(FRAMES)]
        loop.append(time.perf_counter() - start)
    assert np.allclose(np.concatenate(frames), batch)
    fast, slow = statistics.median(vectorized), statistics.median(loop)
    print(f"{LINKS}-link robot, {FRAMES} frames, {tree.size} DOFs")
    print(f"vectorized      {fast * 1e3:8.2f} ms")
    print(f"per-frame loop  {slow * 1e3:8.2f} ms")
    print(f"ratio {slow / fast:.1f}x faster")


if __name__ == "__main__":
    main()
