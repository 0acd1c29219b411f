"""Validity of one configuration at a time, with as little Python as possible around fcl: the
check a planner makes per state. :func:`vizmo.collision.check_batch` vectorizes over many
configurations and pays about 0.5 ms per call for it; a planner asks about one state at a time.

:class:`StateChecker` answers exactly what ``check_batch(world, robots, names=False)`` answers
(the same boundary, touching and containment rules, :mod:`vizmo.collision.validity`), per call:

- A rigid robot on a free base (one body: planar or volumetric, rotational or translational)
  takes a path of its own: its quaternion comes from the Euler angles with ``math``; the
  boundary test is first a ball around the body (its farthest hull vertex) against the
  boundary, and only when that fails the world box and then the hull vertices, as
  ``check_batch`` tests them; then one ``fcl.collide`` against the static obstacles merged into
  one BVH (the world's own). Other robots (articulated, several at once, or among moving
  obstacles) take a scalar forward kinematics of the tree, then loop over their bodies and
  over the body pairs whose boxes meet.
- Containment (a body wholly inside a closed one, which fcl sees as apart) is decided only
  after fcl finds the two apart, and then each connected component of the one is wholly inside
  or wholly outside the other's closed surface, so *any* of its vertices decides it. Each
  closed surface gets a grid of cells: the cells that no triangle's box reaches hold no
  surface, so each connected region of them is all inside or all outside, which the batch test
  (:meth:`Solid.contains`) tells at one point per region when the checker is made. A component
  tries a few spread vertices until one falls in such a cell; when all fall in cells with
  triangles, the exact test decides at the vertex ``check_batch`` uses. A coarser grid per
  robot body first tells whether its origin is within its reach of anything it could lie in or
  contain at all; away from that, no containment test runs.

A checker poses the world's fcl objects, so, like the world, it serves one thread at a time.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import fcl
import numpy as np
import numpy.typing as npt
import scipy.ndimage
import scipy.sparse
import scipy.sparse.csgraph

from vizmo.collision.boxes import BOUNDARY_TOLERANCE, BoolArray
from vizmo.collision.containment import merged
from vizmo.collision.world import ActiveSet, Batch, CollisionWorld, Mover
from vizmo.kinematics.forward import KinematicTree
from vizmo.kinematics.rotations import matrix_to_euler, quaternion_to_matrix
from vizmo.model.arrays import FloatArray
from vizmo.model.environment import Boundary, BoundaryShape, Environment, JointKind, MultiBody
from vizmo.model.geometry import recentring_offset

CELLS = 96
"""Cells along the longest side of a closed surface's grid."""

ALTERNATES = 6
"""Vertices beyond the first that a component tries: its extremes along -x -y -z +x +y +z."""

HULL_LOOP = 32
"""Hulls of up to this many vertices are tested in a Python loop, larger ones with numpy."""

POINT_LOOP = 16
"""Static points tested against a body's box in a Python loop up to this many, else numpy."""

_OUTSIDE, _INSIDE, _MIXED = 0, 1, 2

Point = tuple[float, float, float]
Pose = tuple[float, float, float, float, float, float, float, float, float, float, float, float]
"""A rigid transform as its 3x4 matrix, row by row: r00 r01 r02 x r10 r11 r12 y r20 r21 r22 z."""
Quaternion = tuple[float, float, float, float]
"""(w, x, y, z), unit length."""
PoseCheck = Callable[[Point, Quaternion], bool]
"""``((x, y, z), (qw, qx, qy, qz)) -> valid`` for one rigid robot."""
Check = Callable[[list[float]], bool]
"""One robot's configuration, as a list of its values -> valid."""

IDENTITY: Pose = (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)


def quaternion_pose(position: Point, quaternion: Quaternion) -> Pose:
    """The pose of a position and a unit quaternion (w, x, y, z)."""
    x, y, z = position
    w, a, b, c = quaternion
    aa, bb, cc = a * a, b * b, c * c
    ab, ac, bc = a * b, a * c, b * c
    wa, wb, wc = w * a, w * b, w * c
    return (
        1.0 - 2.0 * (bb + cc),
        2.0 * (ab - wc),
        2.0 * (ac + wb),
        x,
        2.0 * (ab + wc),
        1.0 - 2.0 * (aa + cc),
        2.0 * (bc - wa),
        y,
        2.0 * (ac - wb),
        2.0 * (bc + wa),
        1.0 - 2.0 * (aa + bb),
        z,
    )


def euler_quaternion(rx: float, ry: float, rz: float) -> Quaternion:
    """(w, x, y, z) of Euler angles, R = Rz Ry Rx (as :func:`euler_to_quaternion`)."""
    ca, sa = math.cos(rx * 0.5), math.sin(rx * 0.5)
    cb, sb = math.cos(ry * 0.5), math.sin(ry * 0.5)
    cc, sc = math.cos(rz * 0.5), math.sin(rz * 0.5)
    return (
        cc * cb * ca + sc * sb * sa,
        cc * cb * sa - sc * sb * ca,
        cc * sb * ca + sc * cb * sa,
        sc * cb * ca - cc * sb * sa,
    )


def euler_pose(position: Point, angles: Point) -> Pose:
    """The pose of a position and Euler angles (as :func:`euler_to_matrix`)."""
    x, y, z = position
    rx, ry, rz = angles
    cx, cy, cz = math.cos(rx), math.cos(ry), math.cos(rz)
    sx, sy, sz = math.sin(rx), math.sin(ry), math.sin(rz)
    return (
        cz * cy,
        cz * sy * sx - sz * cx,
        cz * sy * cx + sz * sx,
        x,
        sz * cy,
        sz * sy * sx + cz * cx,
        sz * sy * cx - cz * sx,
        y,
        -sy,
        cy * sx,
        cy * cx,
        z,
    )


def compose(p: Pose, q: Pose) -> Pose:
    """The pose p then q (the matrix product p q)."""
    a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23 = p
    b00, b01, b02, b03, b10, b11, b12, b13, b20, b21, b22, b23 = q
    return (
        a00 * b00 + a01 * b10 + a02 * b20,
        a00 * b01 + a01 * b11 + a02 * b21,
        a00 * b02 + a01 * b12 + a02 * b22,
        a00 * b03 + a01 * b13 + a02 * b23 + a03,
        a10 * b00 + a11 * b10 + a12 * b20,
        a10 * b01 + a11 * b11 + a12 * b21,
        a10 * b02 + a11 * b12 + a12 * b22,
        a10 * b03 + a11 * b13 + a12 * b23 + a13,
        a20 * b00 + a21 * b10 + a22 * b20,
        a20 * b01 + a21 * b11 + a22 * b21,
        a20 * b02 + a21 * b12 + a22 * b22,
        a20 * b03 + a21 * b13 + a22 * b23 + a23,
    )


def _dh_pose(alpha: float, a: float, d: float, theta: float) -> Pose:
    """Craig's DH transform (as :func:`vizmo.kinematics.dh.dh_matrix`)."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    ct, st = math.cos(theta), math.sin(theta)
    return (ct, -st, 0.0, a, st * ca, ct * ca, -sa, -sa * d, st * sa, ct * sa, ca, ca * d)


def _matrix_pose(matrix: npt.ArrayLike) -> Pose:
    m = np.asarray(matrix, np.float64)[:3, :4].ravel().tolist()
    return (m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11])


def pose_quaternion(p: Pose) -> list[float]:
    """(w, x, y, z) of a pose's rotation, by Shepperd's method (as :func:`matrix_to_quaternion`
    picks its formula)."""
    m00, m01, m02, _, m10, m11, m12, _, m20, m21, m22, _ = p
    trace = m00 + m11 + m22
    best = max(trace, m00, m11, m22)
    if trace == best:
        w, x, y, z = 1 + trace, m21 - m12, m02 - m20, m10 - m01
    elif m00 == best:
        w, x, y, z = m21 - m12, 1 + 2 * m00 - trace, m01 + m10, m02 + m20
    elif m11 == best:
        w, x, y, z = m02 - m20, m01 + m10, 1 + 2 * m11 - trace, m12 + m21
    else:
        w, x, y, z = m10 - m01, m02 + m20, m12 + m21, 1 + 2 * m22 - trace
    scale = (-1.0 if w < 0 else 1.0) / math.sqrt(w * w + x * x + y * y + z * z)
    return [w * scale, x * scale, y * scale, z * scale]


class _Cells:
    """A grid over closed surfaces (in one frame). A cell that no triangle's box reaches holds
    no surface, nor does the face it shares with another such cell: each connected region of
    such cells is wholly inside or wholly outside, which ``exact`` at one cell's centre tells
    (once, when the grid is made). Cells that a triangle's box reaches are mixed: their points
    do not share an answer."""

    def __init__(
        self, triangles: FloatArray, margin: float, exact: Callable[[Point], bool], cells: int
    ) -> None:
        lo = triangles.min(axis=1) - margin
        hi = triangles.max(axis=1) + margin
        origin, top = lo.min(axis=0), hi.max(axis=0)
        extent = top - origin
        side = float(extent.max()) / cells if extent.max() > 0 else 1.0
        # One cell more than the box needs: a point of the box never indexes past the grid.
        shape = (np.ceil(extent / side) + 1).astype(np.intp)
        first = np.clip(np.floor((lo - origin) / side), 0, shape - 1).astype(np.intp)
        last = np.clip(np.floor((hi - origin) / side), 0, shape - 1).astype(np.intp)
        mixed = np.zeros(tuple(shape.tolist()), dtype=bool)
        for (x0, y0, z0), (x1, y1, z1) in zip(first.tolist(), last.tolist(), strict=True):
            mixed[x0 : x1 + 1, y0 : y1 + 1, z0 : z1 + 1] = True
        regions, count = scipy.ndimage.label(~mixed)
        _, first = np.unique(regions.ravel(), return_index=True)
        inside = np.zeros(count + 1, dtype=bool)
        for region, flat in zip(range(count + 1), first.tolist(), strict=False):
            if region == 0:
                continue  # the mixed cells
            corner = np.array(np.unravel_index(flat, mixed.shape))
            inside[region] = exact(_point(origin + (corner + 0.5) * side))
        state = np.where(inside[regions], _INSIDE, _OUTSIDE)
        self.state = bytes(np.where(mixed, _MIXED, state).astype(np.uint8).ravel())
        self.lo: Point = (float(origin[0]), float(origin[1]), float(origin[2]))
        self.hi: Point = (float(top[0]), float(top[1]), float(top[2]))
        self.side = side
        self.shape = (int(shape[0]), int(shape[1]), int(shape[2]))
        self.exact = exact

    def lookup(self, x: float, y: float, z: float) -> int:
        """``_INSIDE``, ``_OUTSIDE`` or, in a mixed cell, ``_MIXED``."""
        lx, ly, lz = self.lo
        hx, hy, hz = self.hi
        if x < lx or x > hx or y < ly or y > hy or z < lz or z > hz:
            return _OUTSIDE  # beyond every triangle's box, so outside every surface
        _, ny, nz = self.shape
        side = self.side
        flat = (int((x - lx) / side) * ny + int((y - ly) / side)) * nz + int((z - lz) / side)
        return self.state[flat]

    def decide(self, points: list[Point], pose: Pose) -> bool:
        """Whether a component whose vertices (``points``, the first the one ``check_batch``
        tests) are posed by ``pose`` into this grid's frame lies inside; the component must
        cross no surface of the grid (fcl found it apart)."""
        r00, r01, r02, x, r10, r11, r12, y, r20, r21, r22, z = pose
        lookup = self.lookup
        for px, py, pz in points:
            answer = lookup(
                r00 * px + r01 * py + r02 * pz + x,
                r10 * px + r11 * py + r12 * pz + y,
                r20 * px + r21 * py + r22 * pz + z,
            )
            if answer != _MIXED:
                return answer == _INSIDE
        px, py, pz = points[0]
        return self.exact(
            (
                r00 * px + r01 * py + r02 * pz + x,
                r10 * px + r11 * py + r12 * pz + y,
                r20 * px + r21 * py + r22 * pz + z,
            )
        )


def _inverse_then(p: Pose, q: Pose) -> Pose:
    """The pose p^-1 q (q seen from p's frame)."""
    a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23 = p
    inverse = (
        a00,
        a10,
        a20,
        -(a00 * a03 + a10 * a13 + a20 * a23),
        a01,
        a11,
        a21,
        -(a01 * a03 + a11 * a13 + a21 * a23),
        a02,
        a12,
        a22,
        -(a02 * a03 + a12 * a13 + a22 * a23),
    )
    return compose(inverse, q)


@dataclass(frozen=True)
class _Body:
    """What the per-state checks need of one active body (a robot's or a moving obstacle's)."""

    object: fcl.CollisionObject
    center: Point
    half: Point
    hull: FloatArray
    hull_points: list[Point]
    reach: float
    """Distance from the body origin to its farthest hull vertex."""
    nearest: float
    """The largest, over the body's connected components, of the distance from the body
    origin to the component's nearest vertex: a component lying inside a closed surface puts
    that vertex inside it, so the origin is within this distance of the inside."""
    components: list[list[Point]]
    """Per connected component, the vertices to try (body frame): the one ``check_batch``
    tests, then spread ones."""
    cells: _Cells | None
    """The body's inside (body frame) when its mesh is closed."""
    static_points: FloatArray
    """(P, 3) world points of the static components that fit in the body's box (closed robot
    bodies only: an obstacle component lies inside a body only if the box holds its volume)."""
    static_list: list[Point]
    near: _Near | None = None
    """Where the body's origin must be for containment with a static body to be possible (a
    robot body's); None when it never is."""


def _component_vertices(
    vertices: FloatArray, faces: npt.NDArray[np.int64]
) -> tuple[list[FloatArray], float]:
    """Each connected component's vertices to try: the vertex :class:`Components` keeps (the
    same computation on the same merged mesh), then its extremes along each axis; and the
    body's :attr:`_Body.nearest`."""
    mesh = merged(vertices, faces)
    triangles = np.asarray(mesh.faces, np.intp)
    if len(triangles) == 0:
        return [], 0.0
    points = np.asarray(mesh.vertices, np.float64)
    links = np.concatenate([triangles[:, :2], triangles[:, 1:]])
    size = len(points)
    graph = scipy.sparse.coo_matrix(
        (np.ones(len(links)), (links[:, 0], links[:, 1])), shape=(size, size)
    )
    _, labels = scipy.sparse.csgraph.connected_components(graph, directed=False)
    used = np.unique(triangles)
    names, first = np.unique(labels[used], return_index=True)
    out = []
    nearest = 0.0
    for name, start in zip(names.tolist(), first.tolist(), strict=True):
        members = points[used[labels[used] == name]]
        extremes = [members[members[:, a].argmin()] for a in range(3)]
        extremes += [members[members[:, a].argmax()] for a in range(3)]
        out.append(np.array([points[used[start]], *extremes[:ALTERNATES]]))
        nearest = max(nearest, float(np.sqrt((members**2).sum(axis=1)).min()))
    return out, nearest


def _distinct(vertices: FloatArray) -> list[Point]:
    seen: list[Point] = []
    for row in vertices.tolist():
        point = (row[0], row[1], row[2])
        if point not in seen:
            seen.append(point)
    return seen


def _body_frame(environment: Environment, multibody: MultiBody, body: int) -> FloatArray:
    """(F, 3) -> the mesh vertices of a body in its frame, as the collision geometry holds them."""
    entry = multibody.bodies[body]
    mesh = environment.meshes[entry.mesh]
    return np.asarray(
        np.asarray(mesh.vertices, np.float64) + recentring_offset(mesh, entry.recenter)
    )


def _static_triangles(world: CollisionWorld) -> list[FloatArray]:
    """World-frame triangles (F, 3, 3) of each static body, in the world's static order (the
    order :class:`CollisionWorld` builds them in)."""
    environment = world.environment
    out = []
    for multibody in environment.obstacles:
        if multibody.moving:
            continue
        rest = KinematicTree(multibody).rest_transforms()[0]
        for b, body in enumerate(multibody.bodies):
            faces = np.asarray(environment.meshes[body.mesh].faces, np.intp)
            if len(faces) == 0:
                continue
            local = _body_frame(environment, multibody, b)
            out.append((local @ rest[b, :3, :3].T + rest[b, :3, 3])[faces])
    if len(out) != len(world.static.names):
        raise AssertionError("static bodies out of step with the world's")
    return out


def _static_inside(world: CollisionWorld) -> Callable[[FloatArray], BoolArray] | None:
    """``(N, 3) world points -> (N,)`` whether each lies inside a closed static body (the
    batch test, :meth:`Solid.contains`); None without closed static bodies."""
    static = world.static
    closed = [s for s, solid in enumerate(static.solids) if solid is not None]
    if not closed:
        return None

    def inside(points: FloatArray) -> BoolArray:
        out = np.zeros(len(points), dtype=bool)
        for s in closed:
            solid, matrix = static.solids[s], static.matrices[s]
            assert solid is not None
            boxed = np.flatnonzero(
                np.all((points >= static.lo[s]) & (points <= static.hi[s]), axis=1)
            )
            local = (points[boxed] - matrix[:3, 3]) @ matrix[:3, :3]
            out[boxed[solid.contains(local)]] = True
        return out

    return inside


NEAR_CELLS = 128
"""Cells along the longest side of a near grid at most."""

NEAR_PER_REACH = 8
"""Cells across a body's reach in its near grid at least (when the grid is not too big)."""


def _within(marked: npt.NDArray[np.bool_], distance: float) -> npt.NDArray[np.bool_]:
    """The cells some point of which may lie within ``distance`` (in cells) of a point of a
    marked cell: their centres at most ``distance`` plus a cell's diagonal apart."""
    if not marked.any():
        return np.zeros_like(marked)
    apart = scipy.ndimage.distance_transform_edt(~marked)
    return np.asarray(apart <= distance + math.sqrt(3.0))


class _Near:
    """A grid of what a body may touch with its origin in a cell: a code per cell, ``FAR``
    when no static triangle's box comes within the body's reach (fcl cannot find a contact:
    the body's vertices, hence its triangles, all lie within its reach of its origin),
    ``TOUCH`` when one may, ``CONTAIN`` when containment may also decide: a closed static
    surface or the inside of a closed static body within ``nearest`` (where a component of
    the body lying inside it would put its nearest vertex), or a static point that could lie
    inside the body within its reach."""

    FAR, TOUCH, CONTAIN = 0, 1, 2

    def __init__(
        self,
        every: FloatArray,
        *,
        closed: FloatArray,
        inside: Callable[[FloatArray], BoolArray] | None,
        points: FloatArray,
        reach: float,
        nearest: float,
        margin: float,
    ) -> None:
        every_lo, every_hi = every.min(axis=1) - margin, every.max(axis=1) + margin
        closed_lo, closed_hi = closed.min(axis=1) - margin, closed.max(axis=1) + margin
        lo = np.concatenate([every_lo, points]).min(axis=0)
        hi = np.concatenate([every_hi, points]).max(axis=0)
        side = max(reach / NEAR_PER_REACH, float((hi - lo).max()) / NEAR_CELLS, 1e-9)
        grow = reach + margin + 2 * side
        origin = lo - grow
        shape = (np.floor((hi + grow - origin) / side) + 1).astype(np.intp)

        def marked(boxes_lo: FloatArray, boxes_hi: FloatArray) -> npt.NDArray[np.bool_]:
            first = np.clip(np.floor((boxes_lo - origin) / side), 0, shape - 1).astype(np.intp)
            last = np.clip(np.floor((boxes_hi - origin) / side), 0, shape - 1).astype(np.intp)
            out = np.zeros(tuple(shape.tolist()), dtype=bool)
            for (x0, y0, z0), (x1, y1, z1) in zip(first.tolist(), last.tolist(), strict=True):
                out[x0 : x1 + 1, y0 : y1 + 1, z0 : z1 + 1] = True
            return out

        def within(marked: npt.NDArray[np.bool_], distance: float) -> npt.NDArray[np.bool_]:
            return _within(marked, (distance + margin) / side)

        touch = marked(every_lo, every_hi)
        surfaces = marked(closed_lo, closed_hi)
        if inside is not None:  # each region of unmarked cells is all inside or all outside
            regions, _ = scipy.ndimage.label(~surfaces)
            _, first = np.unique(regions.ravel(), return_index=True)
            corners = np.array(np.unravel_index(first[1:], surfaces.shape)).T.reshape(-1, 3)
            inner = np.r_[False, inside(origin + (corners + 0.5) * side)]
            surfaces |= inner[regions]
        contain = within(surfaces, nearest)
        if len(points):
            contain |= within(marked(points, points), reach)
        codes = np.where(within(touch, reach), self.TOUCH, self.FAR)
        codes[contain] = self.CONTAIN
        self.codes = bytes(codes.astype(np.uint8).ravel())
        self.origin: Point = _point(origin)
        self.top: Point = _point(origin + (shape - 1) * side)
        self.side = side
        self.shape = (int(shape[0]), int(shape[1]), int(shape[2]))

    def __call__(self, x: float, y: float, z: float) -> int:
        """The code of the body's origin at (x, y, z)."""
        ox, oy, oz = self.origin
        tx, ty, tz = self.top
        if x < ox or y < oy or z < oz or x > tx or y > ty or z > tz:
            return self.FAR
        side = self.side
        _, ny, nz = self.shape
        return self.codes[
            (int((x - ox) / side) * ny + int((y - oy) / side)) * nz + int((z - oz) / side)
        ]


def _static_cells(world: CollisionWorld, cells: int) -> _Cells | None:
    """The cells over every closed static body (world frame): inside means inside one."""
    static = world.static
    closed = [s for s, solid in enumerate(static.solids) if solid is not None]
    if not closed:
        return None
    triangles = _static_triangles(world)
    lo, hi = static.lo[closed], static.hi[closed]

    def exact(point: Point) -> bool:
        p = np.array(point)
        for s in np.flatnonzero(np.all((lo <= p) & (p <= hi), axis=1)).tolist():
            solid, matrix = static.solids[closed[s]], static.matrices[closed[s]]
            if (
                solid is not None
                and solid.contains(((p - matrix[:3, 3]) @ matrix[:3, :3])[None])[0]
            ):
                return True
        return False

    return _Cells(np.concatenate([triangles[s] for s in closed]), world.margin, exact, cells)


def _point(row: npt.ArrayLike) -> Point:
    values = np.asarray(row, np.float64).tolist()
    return (values[0], values[1], values[2])


def _active_body(
    world: CollisionWorld, mover: Mover, multibody: MultiBody, g: int, *, cells: int, robot: bool
) -> _Body:
    vertices = _body_frame(world.environment, multibody, mover.bodies[g])
    faces = np.asarray(world.environment.meshes[multibody.bodies[mover.bodies[g]].mesh].faces)
    listed, nearest = _component_vertices(vertices, faces.astype(np.int64))
    primary = mover.components[g].points
    components = [_distinct(v) for v in listed]
    hull = mover.hulls[g]
    reach = float(np.sqrt((hull**2).sum(axis=1)).max(initial=0.0))
    if len(listed) != len(primary) or not all(
        np.array_equal(v[0], p) for v, p in zip(listed, primary, strict=True)
    ):
        components = [[(p[0], p[1], p[2])] for p in primary.tolist()]
        nearest = reach  # components unknown: any vertex may be the one inside
    solid = mover.solids[g]
    body_cells = None
    points = np.zeros((0, 3))
    if solid is not None:
        inside = solid

        def exact(point: Point) -> bool:
            return bool(inside.contains(np.array([point]))[0])

        body_cells = _Cells(vertices[faces], world.margin, exact, cells)
        if robot:
            static = world.static
            points = static.points[static.point_volume <= float(np.prod(2 * mover.half[g]))]
    return _Body(
        object=mover.objects[g],
        center=_point(mover.center[g]),
        half=_point(mover.half[g]),
        hull=hull,
        hull_points=[(p[0], p[1], p[2]) for p in hull.tolist()],
        reach=reach,
        nearest=nearest,
        components=components,
        cells=body_cells,
        static_points=points,
        static_list=[(p[0], p[1], p[2]) for p in points.tolist()],
    )


Box = tuple[float, float, float, float, float, float]
"""lo x y z, hi x y z."""


def _world_box(body: _Body, pose: Pose, margin: float) -> Box:
    """The body's world box, as :func:`world_boxes` computes it."""
    r00, r01, r02, x, r10, r11, r12, y, r20, r21, r22, z = pose
    cx, cy, cz = body.center
    hx, hy, hz = body.half
    wx = r00 * cx + r01 * cy + r02 * cz + x
    wy = r10 * cx + r11 * cy + r12 * cz + y
    wz = r20 * cx + r21 * cy + r22 * cz + z
    ex = abs(r00) * hx + abs(r01) * hy + abs(r02) * hz + margin
    ey = abs(r10) * hx + abs(r11) * hy + abs(r12) * hz + margin
    ez = abs(r20) * hx + abs(r21) * hy + abs(r22) * hz + margin
    return (wx - ex, wy - ey, wz - ez, wx + ex, wy + ey, wz + ez)


SUPPORT_CELLS = 64
"""Cells along each side of each face of a hull's support cube map."""


def _face_directions(axis: int, sign: float, u: FloatArray, v: FloatArray) -> FloatArray:
    """(len(u) * len(v), 3) the unit directions through the points (u, v) of the cube face
    ``sign`` on ``axis``, u along the first other axis, v along the second, u major."""
    uu, vv = np.meshgrid(u, v, indexing="ij")
    others = [a for a in range(3) if a != axis]
    out = np.zeros((uu.size, 3))
    out[:, axis] = sign
    out[:, others[0]] = uu.ravel()
    out[:, others[1]] = vv.ravel()
    return np.asarray(out / np.linalg.norm(out, axis=1, keepdims=True))


class HullSupport:
    """Bounds of a hull's support function ``h(d) = max_p d . p`` over unit directions, on a
    cube map: a direction's cell holds, for every direction in the cell, the upper bound
    ``max_p (c . p + delta |p|)`` and the lower bound ``max_p (c . p - delta |p|)``, with
    ``c`` the cell's centre direction and ``delta`` its largest distance from the corners'
    directions (gnomonic cells are convex, so no direction in one is farther from the centre
    than a corner). An axis of a rotated hull whose bounded extremes are within the box, or
    surely beyond it, needs no test of its vertices."""

    def __init__(self, hull: FloatArray, cells: int = SUPPORT_CELLS) -> None:
        edges = np.linspace(-1.0, 1.0, cells + 1)
        middle = (edges[:-1] + edges[1:]) / 2
        low, high = edges[:-1], edges[1:]
        norms = np.sqrt((hull**2).sum(axis=1))
        upper, lower = [], []
        for axis in range(3):
            for sign in (-1.0, 1.0):
                centre = _face_directions(axis, sign, middle, middle)
                delta = np.max(
                    [
                        np.linalg.norm(_face_directions(axis, sign, u, v) - centre, axis=1)
                        for u in (low, high)
                        for v in (low, high)
                    ],
                    axis=0,
                )
                along, slack = centre @ hull.T, delta[:, None] * norms[None, :]
                upper.append(np.max(along + slack, axis=1))
                lower.append(np.max(along - slack, axis=1))
        self.upper: list[float] = np.concatenate(upper).tolist()
        self.lower: list[float] = np.concatenate(lower).tolist()
        self.cells = cells

    def cell(self, x: float, y: float, z: float) -> int:
        """The index into :attr:`upper` and :attr:`lower` of the unit direction (x, y, z)."""
        ax, ay, az = abs(x), abs(y), abs(z)
        if ax >= ay and ax >= az:
            face, top, u, v = 0, x, y / ax, z / ax
        elif ay >= az:
            face, top, u, v = 2, y, x / ay, z / ay
        else:
            face, top, u, v = 4, z, x / az, y / az
        cells = self.cells
        iu = min(int((u + 1.0) * 0.5 * cells), cells - 1)
        iv = min(int((v + 1.0) * 0.5 * cells), cells - 1)
        return ((face + (top > 0)) * cells + iu) * cells + iv


class _Bounds:
    """``check_batch``'s boundary test of one posed body, in Python: a ball about the body's
    origin first (enough for its vertices to be inside), then the world box (enough), then the
    hull vertices (the rule)."""

    def __init__(self, boundary: Boundary, body: _Body, margin: float) -> None:
        self.boundary, self.body, self.margin = boundary, body, margin
        self.box = boundary.shape is BoundaryShape.BOX
        grow = body.reach + margin
        tolerance = BOUNDARY_TOLERANCE
        if self.box:
            self.axes = len(boundary.ranges)
            self.ball = [(lo + grow, hi - grow) for lo, hi in boundary.ranges]
            self.limits = list(boundary.ranges)
            self.loose = [(lo - tolerance, hi + tolerance) for lo, hi in boundary.ranges]
            self.support = HullSupport(body.hull)
        else:
            self.axes = len(boundary.center)
            self.center = list(boundary.center)
            room = boundary.radius - grow
            self.ball_limit = room * room if room >= 0 else -1.0
            self.radius = boundary.radius
            self.loose_radius = boundary.radius + tolerance

    def ball_inside(self, x: float, y: float, z: float) -> bool:
        if self.box:
            (ax, bx), (ay, by) = self.ball[0], self.ball[1]
            if not (ax <= x <= bx and ay <= y <= by):
                return False
            return self.axes == 2 or self.ball[2][0] <= z <= self.ball[2][1]
        squared = 0.0
        for value, c in zip((x, y, z), self.center, strict=False):
            squared += (value - c) ** 2
        return squared <= self.ball_limit

    def inside(self, pose: Pose) -> bool:
        box = _world_box(self.body, pose, self.margin)
        if self.box:
            # The hull's extremes along each axis whose box test fails (the others hold).
            for a, (lo, hi) in enumerate(self.limits):
                if box[a] >= lo and box[a + 3] <= hi:
                    continue
                r0, r1, r2, t = pose[4 * a : 4 * a + 4]
                support = self.support
                # The hull's largest coordinate along the axis is t + h(r), its least t - h(-r).
                ahead, behind = support.cell(r0, r1, r2), support.cell(-r0, -r1, -r2)
                if t + support.upper[ahead] <= hi and t - support.upper[behind] >= lo:
                    continue
                loose_lo, loose_hi = self.loose[a]
                if t + support.lower[ahead] > loose_hi or t - support.lower[behind] < loose_lo:
                    return False
                if len(self.body.hull_points) > HULL_LOOP:
                    values = self.body.hull @ np.array((r0, r1, r2))
                    if float(values.min()) + t < loose_lo or float(values.max()) + t > loose_hi:
                        return False
                    continue
                for px, py, pz in self.body.hull_points:
                    if not loose_lo <= r0 * px + r1 * py + r2 * pz + t <= loose_hi:
                        return False
            return True
        else:
            farthest = 0.0
            for a, c in enumerate(self.center):
                farthest += max(abs(box[a] - c), abs(box[a + 3] - c)) ** 2
            if farthest <= self.radius**2:
                return True
        if len(self.body.hull_points) > HULL_LOOP:
            matrix = np.array(pose).reshape(3, 4)
            points = self.body.hull @ matrix[:, :3].T + matrix[:, 3]
            offsets = points[:, : self.axes] - np.array(self.center)
            return bool(np.all(np.sqrt((offsets**2).sum(axis=1)) <= self.loose_radius))
        r00, r01, r02, x, r10, r11, r12, y, r20, r21, r22, z = pose
        axes = self.axes
        for px, py, pz in self.body.hull_points:
            world = (
                r00 * px + r01 * py + r02 * pz + x,
                r10 * px + r11 * py + r12 * pz + y,
                r20 * px + r21 * py + r22 * pz + z,
            )
            squared = 0.0
            for a in range(axes):
                squared += (world[a] - self.center[a]) ** 2
            if not math.sqrt(squared) <= self.loose_radius:
                return False
        return True


def _static_contained(body: _Body, static_cells: _Cells | None, pose: Pose, margin: float) -> bool:
    """Whether a posed robot body that fcl finds apart from every static obstacle lies inside a
    closed one, or a static component lies inside the body (when it is closed)."""
    if static_cells is not None:
        for points in body.components:
            if static_cells.decide(points, pose):
                return True
    return _points_inside(body, pose, margin)


def _points_inside(body: _Body, pose: Pose, margin: float) -> bool:
    """Whether a static component lies inside a posed closed robot body (that fcl finds apart
    from every static obstacle)."""
    cells = body.cells
    count = len(body.static_list)
    if cells is None or count == 0:
        return False
    lx, ly, lz, hx, hy, hz = _world_box(body, pose, margin)
    if count <= POINT_LOOP:
        near = [
            p
            for p in body.static_list
            if lx <= p[0] <= hx and ly <= p[1] <= hy and lz <= p[2] <= hz
        ]
    else:
        every = body.static_points
        chosen = (
            (every[:, 0] >= lx)
            & (every[:, 0] <= hx)
            & (every[:, 1] >= ly)
            & (every[:, 1] <= hy)
            & (every[:, 2] >= lz)
            & (every[:, 2] <= hz)
        )
        near = [(p[0], p[1], p[2]) for p in every[chosen].tolist()]
    if not near:
        return False
    inverse = _inverse_then(pose, IDENTITY)
    return any(cells.decide([p], inverse) for p in near)


def _rigid_pose_check(checker: StateChecker, body: _Body) -> PoseCheck:
    """The check of one rigid robot body posed by position and unit quaternion (w, x, y, z),
    with nothing else active (no moving obstacles). The common path (inside the boundary's
    ball test, apart from the obstacles, far from anything it could contain or lie in) makes
    no call but fcl's."""
    world = checker.world
    margin = world.margin
    boundary = world.environment.boundary
    bounds = None if boundary is None else _Bounds(boundary, body, margin)
    static = world.static.merged
    static_cells = checker.static_cells
    near = body.near
    obj = body.object
    set_rotation, set_translation = obj.setQuatRotation, obj.setTranslation
    collide, request, result = fcl.collide, checker.request, checker.result
    translation = np.zeros(3)
    box = bounds is not None and bounds.box
    if bounds is not None and box:
        (ax, bx), (ay, by) = bounds.ball[0], bounds.ball[1]
        az, bz = bounds.ball[2] if bounds.axes == 3 else (-math.inf, math.inf)
    else:  # no box: the ball test of a sphere boundary decides
        ax = ay = az = math.inf
        bx = by = bz = -math.inf
    components = body.components
    points = body.cells is not None and len(body.static_list) > 0
    lx = ly = lz = hx = hy = hz = step = 1.0
    states, sy, sz = b"", 1, 1
    if static_cells is not None:
        lx, ly, lz = static_cells.lo
        hx, hy, hz = static_cells.hi
        step, states = static_cells.side, static_cells.state
        _, sy, sz = static_cells.shape
    if near is not None:
        ox, oy, oz = near.origin
        tx, ty, tz = near.top
        side, (_, ny, nz), codes = near.side, near.shape, near.codes
    else:  # every origin is "far": nothing static
        ox = oy = oz = math.inf
        tx = ty = tz = -math.inf
        side, ny, nz, codes = 1.0, 1, 1, b""
    touch, contain = _Near.TOUCH, _Near.CONTAIN

    def check(position: Point, quaternion: Quaternion) -> bool:
        x, y, z = position
        if (
            bounds is not None
            and not (ax <= x <= bx and ay <= y <= by and az <= z <= bz)
            and (box or not bounds.ball_inside(x, y, z))
            and not bounds.inside(quaternion_pose(position, quaternion))
        ):
            return False
        if not (ox <= x <= tx and oy <= y <= ty and oz <= z <= tz):
            return True  # far from everything static
        code = codes[(int((x - ox) / side) * ny + int((y - oy) / side)) * nz + int((z - oz) / side)]
        if code < touch:
            return True
        set_rotation(quaternion)
        translation[0] = x
        translation[1] = y
        translation[2] = z
        set_translation(translation)
        if collide(obj, static, request, result):
            result.contacts.clear()
            return False
        if code < contain:
            return True
        pose = quaternion_pose(position, quaternion)
        if static_cells is not None:
            r00, r01, r02, _, r10, r11, r12, _, r20, r21, r22, _ = pose
            for candidates in components:
                # The first vertex's cell, inline; the other cases through decide().
                px, py, pz = candidates[0]
                wx = r00 * px + r01 * py + r02 * pz + x
                wy = r10 * px + r11 * py + r12 * pz + y
                wz = r20 * px + r21 * py + r22 * pz + z
                if wx < lx or wy < ly or wz < lz or wx > hx or wy > hy or wz > hz:
                    continue
                state = states[
                    (int((wx - lx) / step) * sy + int((wy - ly) / step)) * sz
                    + int((wz - lz) / step)
                ]
                if state == _OUTSIDE:
                    continue
                if state == _INSIDE or static_cells.decide(candidates, pose):
                    return False
        return not (points and _points_inside(body, pose, margin))

    return check


def _rigid_config_check(tree: KinematicTree, pose: PoseCheck) -> Check:
    """The configuration check of a one-body robot on a free base, over ``pose``."""
    base = tree.free_bases[0]
    position, turns = list(base.position), list(base.rotation)
    ix, iy = position[0], position[1]
    iz = position[2] if len(position) == 3 else -1
    if len(turns) == 3:
        ia, ib, ic = turns

        def volumetric(v: list[float]) -> bool:
            turn = euler_quaternion(v[ia], v[ib], v[ic])
            return pose((v[ix], v[iy], v[iz] if iz >= 0 else 0.0), turn)

        return volumetric
    if len(turns) == 1:
        it = turns[0]
        cos, sin = math.cos, math.sin

        def planar(v: list[float]) -> bool:
            half = v[it] * 0.5
            return pose((v[ix], v[iy], v[iz] if iz >= 0 else 0.0), (cos(half), 0.0, 0.0, sin(half)))

        return planar

    def translational(v: list[float]) -> bool:
        return pose((v[ix], v[iy], v[iz] if iz >= 0 else 0.0), (1.0, 0.0, 0.0, 0.0))

    return translational


class _TreePoses:
    """Forward kinematics of one multibody for one configuration, in Python (the same
    products as :class:`KinematicTree`): the poses of the bodies that have geometry."""

    def __init__(self, tree: KinematicTree, bodies: list[int]) -> None:
        self.count = tree.body_count
        free = {base.body for base in tree.free_bases}
        self.rest = {b: _matrix_pose(m) for b, m in tree.rest_roots.items() if b not in free}
        self.bases = [(b.body, list(b.position), list(b.rotation)) for b in tree.free_bases]
        self.steps = [
            (
                s.parent,
                s.child,
                s.kind,
                list(s.columns),
                _matrix_pose(s.to_dh),
                _matrix_pose(s.to_child),
                s.dh,
            )
            for s in tree.steps
        ]
        self.bodies = bodies

    def __call__(self, v: list[float]) -> list[Pose]:
        poses: list[Pose | None] = [None] * self.count
        for b, rest in self.rest.items():
            poses[b] = rest
        for b, position, rotation in self.bases:
            where = [v[c] for c in position] + [0.0] * (3 - len(position))
            if len(rotation) == 3:
                angles = (v[rotation[0]], v[rotation[1]], v[rotation[2]])
            else:
                angles = (0.0, 0.0, v[rotation[0]] if rotation else 0.0)
            poses[b] = euler_pose((where[0], where[1], where[2]), angles)
        for parent, child, kind, columns, to_dh, to_child, (alpha, a, d, theta) in self.steps:
            if kind is JointKind.REVOLUTE:
                dh = _dh_pose(alpha, a, d, v[columns[0]])
            elif kind is JointKind.PRISMATIC:
                dh = _dh_pose(alpha, a, v[columns[0]], theta)
            elif kind is JointKind.SPHERICAL:
                dh = _dh_pose(v[columns[1]], a, d, v[columns[0]])
            else:
                dh = _dh_pose(alpha, a, d, theta)
            placed = poses[parent]
            assert placed is not None
            poses[child] = compose(placed, compose(compose(to_dh, dh), to_child))
        out = []
        for b in self.bodies:
            pose = poses[b]
            assert pose is not None
            out.append(pose)
        return out


class _General:
    """The check of any set of robots (articulated, several, among moving obstacles): scalar
    forward kinematics, then loops over bodies and over the pairs whose boxes meet."""

    def __init__(self, checker: StateChecker, robots: tuple[int, ...]) -> None:
        world = checker.world
        self.checker, self.world, self.robots = checker, world, robots
        batch = Batch({k: np.zeros((1, world.robots[k].tree.size)) for k in robots}, {}, 1)
        active = ActiveSet(world, batch)
        self.bodies: list[_Body] = [b for k in robots for b in checker.robot_bodies(k)]
        self.robot_count = len(self.bodies)
        self.kinematics = [_TreePoses(world.robots[k].tree, world.robots[k].bodies) for k in robots]
        obstacles = world.environment.obstacles
        self.rest: list[Pose] = []
        for mover, k, is_robot in active.movers:
            if is_robot:
                continue
            rest = mover.tree.rest_transforms()[0]
            for g in range(len(mover.bodies)):
                self.bodies.append(
                    _active_body(world, mover, obstacles[k], g, cells=checker.cells, robot=False)
                )
                self.rest.append(_matrix_pose(rest[mover.bodies[g]]))
        self.rest_quaternions = [pose_quaternion(p) for p in self.rest]
        self.rest_translations = [np.array(p[3::4]) for p in self.rest]
        boundary = world.environment.boundary
        self.bounds = (
            None
            if boundary is None
            else [_Bounds(boundary, b, world.margin) for b in self.bodies[: self.robot_count]]
        )
        self.pairs: list[tuple[int, int]] = [(a, b) for a, b in active.pairs.tolist()]
        self.closed = any(b.cells is not None for b in self.bodies) or (
            checker.static_cells is not None
        )

    def check(self, configs: Mapping[int, list[float]]) -> bool:
        poses: list[Pose] = []
        for k, kinematics in zip(self.robots, self.kinematics, strict=True):
            poses.extend(kinematics(configs[k]))
        robot_count = self.robot_count
        if self.bounds is not None:
            for bounds, pose in zip(self.bounds, poses, strict=True):
                if not bounds.ball_inside(pose[3], pose[7], pose[11]) and not bounds.inside(pose):
                    return False
        bodies = self.bodies
        for g in range(robot_count):
            pose = poses[g]
            obj = bodies[g].object
            obj.setQuatRotation(pose_quaternion(pose))
            obj.setTranslation(np.array(pose[3::4]))
        for g, (quaternion, translation) in enumerate(
            zip(self.rest_quaternions, self.rest_translations, strict=True)
        ):
            obj = bodies[robot_count + g].object
            obj.setQuatRotation(quaternion)
            obj.setTranslation(translation)
        poses.extend(self.rest)
        checker, world = self.checker, self.world
        collide, request, result = fcl.collide, checker.request, checker.result
        static = world.static.merged
        near_codes = []
        for g in range(robot_count):
            near, pose = bodies[g].near, poses[g]
            code = _Near.FAR if near is None else near(pose[3], pose[7], pose[11])
            near_codes.append(code)
            if (
                static is not None
                and code >= _Near.TOUCH
                and collide(bodies[g].object, static, request, result)
            ):
                result.contacts.clear()
                return False
        margin = world.margin
        boxes: dict[int, Box] = {}
        apart: list[tuple[int, int]] = []
        for a, b in self.pairs:
            box_a = boxes.get(a)
            if box_a is None:
                box_a = boxes[a] = _world_box(bodies[a], poses[a], margin)
            box_b = boxes.get(b)
            if box_b is None:
                box_b = boxes[b] = _world_box(bodies[b], poses[b], margin)
            if (
                box_a[0] <= box_b[3]
                and box_b[0] <= box_a[3]
                and box_a[1] <= box_b[4]
                and box_b[1] <= box_a[4]
                and box_a[2] <= box_b[5]
                and box_b[2] <= box_a[5]
            ):
                if collide(bodies[a].object, bodies[b].object, request, result):
                    result.contacts.clear()
                    return False
                apart.append((a, b))
        if not self.closed:
            return True
        for a, b in apart:
            for x, y in ((a, b), (b, a)):
                cells = bodies[y].cells
                if cells is None:
                    continue
                relative = _inverse_then(poses[y], poses[x])
                if any(cells.decide(points, relative) for points in bodies[x].components):
                    return False
        static_cells = checker.static_cells
        for g in range(robot_count):
            if near_codes[g] == _Near.CONTAIN and _static_contained(
                bodies[g], static_cells, poses[g], margin
            ):
                return False
        return True


class StateChecker:
    """Per-configuration validity on a :class:`CollisionWorld`, the same answers as
    ``check_batch(world, robots, names=False)``."""

    def __init__(self, world: CollisionWorld, *, cells: int = CELLS) -> None:
        self.world = world
        self.cells = cells
        self.request = fcl.CollisionRequest()
        self.result = fcl.CollisionResult()
        self.static_cells = _static_cells(world, cells)
        self.static_inside = _static_inside(world)
        closed = [s for s, solid in enumerate(world.static.solids) if solid is not None]
        triangles = _static_triangles(world)
        self.static_triangles = np.concatenate([np.zeros((0, 3, 3)), *triangles])
        self.closed_triangles = np.concatenate(
            [np.zeros((0, 3, 3)), *(triangles[s] for s in closed)]
        )
        self._bodies: dict[int, list[_Body]] = {}
        self._rigid: dict[int, tuple[PoseCheck, Check]] = {}
        self._general: dict[tuple[int, ...], _General] = {}
        if not world.moving:
            for k, mover in enumerate(world.robots):
                tree = mover.tree
                if tree.body_count == 1 and len(tree.free_bases) == 1 and len(mover.bodies) == 1:
                    pose = _rigid_pose_check(self, self.robot_bodies(k)[0])
                    self._rigid[k] = (pose, _rigid_config_check(tree, pose))

    def robot_bodies(self, robot: int) -> list[_Body]:
        """The per-state data of robot ``robot``'s bodies (made once)."""
        if robot not in self._bodies:
            mover = self.world.robots[robot]
            multibody = self.world.environment.robots[robot]
            bodies = [
                _active_body(self.world, mover, multibody, g, cells=self.cells, robot=True)
                for g in range(len(mover.bodies))
            ]
            self._bodies[robot] = [self._with_near(body) for body in bodies]
        return self._bodies[robot]

    def _with_near(self, body: _Body) -> _Body:
        if len(self.static_triangles) == 0:
            return body
        points = body.static_points if body.cells is not None else np.zeros((0, 3))
        near = _Near(
            self.static_triangles,
            closed=self.closed_triangles,
            inside=self.static_inside,
            points=points,
            reach=body.reach,
            nearest=body.nearest,
            margin=self.world.margin,
        )
        return dataclasses.replace(body, near=near)

    def valid(self, robots: Mapping[int, npt.ArrayLike]) -> bool:
        """Whether one configuration of each given robot (robot index -> (D,)) is valid;
        robots not given take no part, moving obstacles stand at rest."""
        if len(robots) == 1:
            ((k, q),) = robots.items()
            rigid = self._rigid.get(k)
            if rigid is not None:
                return rigid[1](self._values(k, q))
        general = self._plan(robots)
        return general.check({k: self._values(k, q) for k, q in robots.items()})

    def valid_many(self, robots: Mapping[int, npt.ArrayLike]) -> BoolArray:
        """(N,) :meth:`valid` of each row of robot index -> (N, D) configurations."""
        rows: dict[int, list[list[float]]] = {}
        for k, q in robots.items():
            self._index(k)
            array = np.asarray(q, np.float64)
            size = self.world.robots[k].tree.size
            if array.ndim != 2 or array.shape[1] != size:
                raise ValueError(
                    f"robot {k}: configurations must be (N, {size}), got {array.shape}"
                )
            rows[k] = array.tolist()
        sizes = {len(r) for r in rows.values()}
        if len(sizes) > 1:
            raise ValueError(f"every robot needs the same number of configurations: {sizes}")
        count = sizes.pop() if sizes else 0
        if len(rows) == 1:
            ((k, values),) = rows.items()
            rigid = self._rigid.get(k)
            if rigid is not None:
                check = rigid[1]
                return np.array([check(v) for v in values], dtype=bool)
        general = self._plan(rows)
        return np.array(
            [general.check({k: r[i] for k, r in rows.items()}) for i in range(count)], dtype=bool
        )

    def pose_check(self, robot: int) -> PoseCheck | None:
        """For a rigid robot on a free base (among no moving obstacles), its check by pose,
        ``((x, y, z), (qw, qx, qy, qz)) -> valid``: what :meth:`valid` answers for that robot
        alone at the configuration of the pose (for a planar base z = 0 and the quaternion a
        turn about z; for a translational one the identity). None for other robots. Planners'
        states hold quaternions: no Euler angles on the way."""
        self._index(robot)
        rigid = self._rigid.get(robot)
        return None if rigid is None else rigid[0]

    def valid_pose(
        self, robot: int, position: Sequence[float], quaternion: Sequence[float]
    ) -> bool:
        """Validity of robot ``robot`` alone, one rigid body on a free base, at a base
        ``position`` (x y z) and unit ``quaternion`` (w x y z)."""
        x, y, z = (float(v) for v in position)
        w, a, b, c = (float(v) for v in quaternion)
        check = self.pose_check(robot)
        if check is not None:
            return check((x, y, z), (w, a, b, c))
        tree = self.world.robots[robot].tree
        if len(tree.free_bases) != 1 or tree.body_count != 1:
            raise ValueError(f"robot {robot} is not one rigid body on a free base")
        base = tree.free_bases[0]
        config = np.zeros(tree.size)
        config[base.position] = (x, y, z)[: len(base.position)]
        angles = matrix_to_euler(quaternion_to_matrix(np.array([w, a, b, c])))
        if len(base.rotation) == 3:
            config[base.rotation] = angles
        elif base.rotation:
            config[base.rotation] = angles[2]
        return self.valid({robot: config})

    def _index(self, robot: int) -> None:
        if not 0 <= robot < len(self.world.robots):
            raise ValueError(f"robot {robot} does not exist")

    def _values(self, robot: int, q: npt.ArrayLike) -> list[float]:
        self._index(robot)
        array = np.asarray(q, np.float64)
        size = self.world.robots[robot].tree.size
        if array.shape != (size,):
            raise ValueError(f"robot {robot}: a configuration must be ({size},), got {array.shape}")
        values: list[float] = array.tolist()
        return values

    def _plan(self, robots: Mapping[int, object]) -> _General:
        key = tuple(sorted(robots))
        for k in key:
            self._index(k)
        if key not in self._general:
            self._general[key] = _General(self, key)
        return self._general[key]
