"""Clearance: the smallest distance between the robots and the obstacles, with the closest
points, per configuration (fcl ``distance``; zero when touching or intersecting).

Distance queries cost 10-50 collision checks each, so this is for showing a configuration,
not for the inner loop of a planner. Distances are between surfaces: a robot wholly inside a
closed obstacle, invalid by the containment rule of :mod:`vizmo.collision.validity`, has the
distance to the obstacle's surface.
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np

from vizmo.collision.world import ActiveSet, Batch, CollisionWorld, Configs, fcl_poses
from vizmo.model.arrays import FloatArray


@dataclass(frozen=True)
class Clearance:
    distance: FloatArray
    """(N,) smallest robot-obstacle distance; inf when there is nothing to measure."""
    points: FloatArray
    """(N, 2, 3) the closest point on the robot, then on the obstacle (world frame); NaN
    where the distance is inf."""
    pairs: list[tuple[str, str] | None]
    """Per configuration the closest (robot part, obstacle part), None when there is none."""


def clearance(
    world: CollisionWorld, robots: Configs, obstacles: Configs | None = None
) -> Clearance:
    """Clearance of each configuration: every robot body against the static obstacles (one
    merged BVH, whose triangle index names the obstacle) and the moving ones."""
    batch = Batch.of(world, robots, obstacles)
    active = ActiveSet(world, batch)
    static = world.static
    transforms = active.transforms(batch)
    quaternions, translations = fcl_poses(transforms)
    robot = set(active.robot_bodies.tolist())
    moving = [g for g in range(active.size) if g not in robot]
    request = fcl.DistanceRequest(enable_nearest_points=True)
    distance = np.full(batch.size, np.inf)
    points = np.full((batch.size, 2, 3), np.nan)
    pairs: list[tuple[str, str] | None] = [None] * batch.size
    for i in range(batch.size):
        for g in range(active.size):
            k = i * active.size + g
            active.objects[g].setQuatRotation(quaternions[k])
            active.objects[g].setTranslation(translations[k])
        for g in active.robot_bodies.tolist():
            body = active.objects[g]
            targets = [(h, active.objects[h], active.names[h]) for h in moving]
            if static.merged is not None:
                targets.insert(0, (-1, static.merged, ""))
            for h, other, name in targets:
                result = fcl.DistanceResult()
                d = max(0.0, float(fcl.distance(body, other, request, result)))
                if d < distance[i]:
                    distance[i] = d
                    points[i] = result.nearest_points
                    if h < 0:
                        name = static.names[static.body_of_triangle(result.b2)]
                    pairs[i] = (active.names[g], name)
    return Clearance(distance, points, pairs)
