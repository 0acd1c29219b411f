"""Collision geometry: one fcl BVH (OBBRSS, as OMPL.app uses) per mesh, shared by every body
that uses it.

A body's geometry is its mesh with the vertices moved into the body frame by the mesh's
recentring offset (``-a(COM)`` etc.), so that the body's world transform is the pose fcl
needs. Meshes are surfaces to fcl: a body wholly inside another without touching its
triangles does not collide with it there, so each geometry also keeps what the containment
test needs (:mod:`vizmo.collision.containment`); distances still measure the surfaces.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import fcl
import numpy as np
import scipy.spatial

from vizmo.collision.containment import Components, Solid, merged
from vizmo.model.arrays import FloatArray, IntArray
from vizmo.model.environment import Body
from vizmo.model.geometry import Mesh, recentring_offset


def bvh_model(vertices: np.ndarray, faces: np.ndarray) -> fcl.BVHModel:
    """An OBBRSS bounding-volume hierarchy of a triangle mesh."""
    model = fcl.BVHModel()
    model.beginModel(len(vertices), len(faces))
    model.addSubModel(np.asarray(vertices, np.float64), np.asarray(faces, np.int64))
    model.endModel()
    return model


def hull_points(vertices: np.ndarray) -> FloatArray:
    """The vertices of the convex hull (all vertices when the mesh is flat or tiny): every
    point of the mesh lies in a convex region exactly when these do."""
    points = np.unique(np.asarray(vertices, np.float64), axis=0)
    if len(points) <= 8:
        return points
    try:
        return np.asarray(points[scipy.spatial.ConvexHull(points).vertices])
    except scipy.spatial.QhullError:
        return points


@dataclass(frozen=True)
class BodyGeometry:
    """A mesh in its body frame, with what the checks need of it."""

    vertices: FloatArray
    faces: IntArray
    model: fcl.BVHModel
    center: FloatArray
    """(3,) centre of the axis-aligned box around the vertices (body frame)."""
    half: FloatArray
    """(3,) half extents of that box."""
    hull: FloatArray
    """(H, 3) convex-hull vertices, for the boundary test."""
    components: Components
    """Its connected components, for the containment test."""
    solid: Solid | None
    """The inside of the mesh, None when it is not closed."""

    @classmethod
    def of(cls, mesh: Mesh, offset: np.ndarray) -> BodyGeometry:
        vertices = np.asarray(mesh.vertices, np.float64) + offset
        lo, hi = vertices.min(axis=0), vertices.max(axis=0)
        shared = merged(vertices, mesh.faces)
        solid = Solid.of(shared)
        return cls(
            vertices=vertices,
            faces=np.asarray(mesh.faces, np.int64),
            model=bvh_model(vertices, mesh.faces),
            center=(lo + hi) / 2,
            half=(hi - lo) / 2,
            hull=hull_points(vertices),
            components=Components.of(shared, measured=solid is not None and solid.winding),
            solid=solid,
        )


@dataclass
class GeometryCache:
    """Body geometries keyed by mesh name and recentring, so a mesh's BVH is built once.

    Bodies whose mesh has no triangles get ``None``: they take no part in collision checks.
    """

    meshes: dict[str, Mesh]
    built: dict[tuple[str, str], BodyGeometry | None] = field(default_factory=dict)

    def get(self, body: Body) -> BodyGeometry | None:
        key = (body.mesh, str(body.recenter))
        if key not in self.built:
            if body.mesh not in self.meshes:
                raise KeyError(f"mesh {body.mesh!r} is not loaded")
            mesh = self.meshes[body.mesh]
            self.built[key] = (
                BodyGeometry.of(mesh, recentring_offset(mesh, body.recenter))
                if len(mesh.faces)
                else None
            )
        return self.built[key]
