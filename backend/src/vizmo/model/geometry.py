"""Triangle meshes as arrays."""

from __future__ import annotations

import numpy as np

from vizmo.model.arrays import DomainModel, Floats, Ints


class Mesh(DomainModel):
    """A triangle mesh: ``vertices`` (V, 3) float64 and ``faces`` (F, 3) int64, 0-based."""

    vertices: Floats
    faces: Ints

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) array of the minimum and maximum corner; zeros for an empty mesh."""
        if len(self.vertices) == 0:
            return np.zeros((2, 3))
        return np.stack([self.vertices.min(axis=0), self.vertices.max(axis=0)])

    @property
    def vertex_mean(self) -> np.ndarray:
        """The average of the vertices: the origin that ``-a(COM)`` recentres to."""
        if len(self.vertices) == 0:
            return np.zeros(3)
        return np.asarray(self.vertices.mean(axis=0))


def recentring_offset(mesh: Mesh, recenter: str) -> np.ndarray:
    """The translation added to a mesh's vertices to put them in its body's frame (before the
    body's transform): ``-a(COM)`` moves the vertex mean to the origin, ``-a(Surface)`` only
    its x and z, ``-a(None)`` nothing. ``recenter`` is a :class:`Recenter` value."""
    mean = mesh.vertex_mean
    if recenter == "com":
        return -mean
    if recenter == "surface":
        return np.array([-mean[0], 0.0, -mean[2]])
    return np.zeros(3)
