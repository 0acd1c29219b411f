"""A campus and a route as a Vizmo scene, for the renderer to draw: the ground, the ways as
flat strips (roads wide, paths narrow), the buildings' footprints extruded to their heights,
each leg of the route as a strip in its mode's colour, and a traveller that follows the
route (its path, so the picture shows its trail and a movie its trip).

Campus metres map to scene units as they are: x east, y north, z up. Meshes are given in
world coordinates (no recentring), every body at the identity.
"""

from __future__ import annotations

import mapbox_earcut
import numpy as np
import trimesh

from vizmo.model import (
    BaseMotion,
    BaseType,
    Body,
    Boundary,
    BoundaryShape,
    Environment,
    Mesh,
    MultiBody,
    MultiBodyKind,
    Path,
    Recenter,
)
from vizmo.navigator.campus import Campus, Mode, Place, PlaceKind, Point
from vizmo.navigator.routing import Route, Step

MODE_RGB = {
    Mode.WALK: (0.184, 0.620, 0.267),
    Mode.WHEELCHAIR: (0.047, 0.522, 0.600),
    Mode.BIKE: (0.941, 0.549, 0.0),
    Mode.CAR: (0.878, 0.192, 0.192),
    Mode.BUS: (0.098, 0.443, 0.761),
}
"""The modes' colours, as the navigator page draws them."""
BUILDING_RGB = (0.78, 0.76, 0.72)
PLACE_RGB = {PlaceKind.PARKING: (0.93, 0.93, 0.9), PlaceKind.LANDMARK: (0.7, 0.85, 0.7)}
ROAD_WIDTH, PATH_WIDTH, ROUTE_WIDTH = 8.0, 3.0, 4.0
ROAD_Z, PATH_Z, ROUTE_LIFT = 0.05, 0.1, 0.3
"""The heights of the ways' strips and the route's: paths over roads where they cross, the
route over both."""
STEP = 5.0
"""Metres between the traveller's frames along the route."""
MARGIN = 20.0


def _mesh(made: trimesh.Trimesh) -> Mesh:
    return Mesh(vertices=np.asarray(made.vertices), faces=np.asarray(made.faces))


def _moved(x: float, y: float, z: float) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = (x, y, z)
    return matrix


def strips(lines: list[list[Point]], width: float, z: float) -> Mesh | None:
    """Flat strips of ``width`` along polylines at height ``z``, facing up: a rectangle for
    each segment, reaching ``width / 2`` past its ends so that the rectangles of a bend
    overlap (no gap on its outer side). Vectorized over every segment of every line, as a
    real campus has ten thousand ways. None when no segment has a length."""
    parts = [np.asarray(line, np.float64) for line in lines if len(line) > 1]
    if not parts:
        return None
    ends = np.concatenate([np.stack([p[:-1], p[1:]], axis=1) for p in parts])  # (S, 2, 2)
    along = ends[:, 1] - ends[:, 0]
    length = np.hypot(along[:, 0], along[:, 1])
    kept = length > 1e-9
    if not kept.any():
        return None
    ends, unit = ends[kept], along[kept] / length[kept, None]
    half = width / 2
    left = np.column_stack([-unit[:, 1], unit[:, 0]]) * half
    back, front = ends[:, 0] - unit * half, ends[:, 1] + unit * half
    corners = np.stack([back - left, front - left, front + left, back + left], axis=1)
    vertices = np.column_stack([corners.reshape(-1, 2), np.full(len(corners) * 4, z)])
    first = 4 * np.arange(len(corners))[:, None]
    faces = np.concatenate([first + [0, 1, 2], first + [0, 2, 3]])
    return Mesh(vertices=vertices, faces=faces)


def prisms(footprints: list[list[Point]], heights: list[float]) -> Mesh:
    """Footprints extruded from the ground to their heights (at least 0.1 m): a roof
    triangulated by earcut and a wall quad for each edge, outward whichever way a footprint
    winds."""
    vertices: list[np.ndarray] = []
    faces: list[np.ndarray] = []
    count = 0
    for footprint, height in zip(footprints, heights, strict=True):
        ring = np.asarray(footprint, np.float64)
        if len(ring) > 1 and np.array_equal(ring[0], ring[-1]):
            ring = ring[:-1]
        x, y = ring[:, 0], ring[:, 1]
        if np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)) < 0:
            ring = ring[::-1]  # counter-clockwise seen from above
        n, top = len(ring), max(height, 0.1)
        roof = mapbox_earcut.triangulate_float64(ring, np.array([n], np.uint32)).reshape(-1, 3)
        k = np.arange(n)
        nxt = (k + 1) % n
        walls = np.concatenate(
            [np.column_stack([k, nxt, n + nxt]), np.column_stack([k, n + nxt, n + k])]
        )
        vertices += [np.column_stack([ring, np.zeros(n)]), np.column_stack([ring, np.full(n, top)])]
        faces += [roof + n + count, walls + count]
        count += 2 * n
    return Mesh(vertices=np.concatenate(vertices), faces=np.concatenate(faces))


def _obstacle(mesh: str, rgb: tuple[float, float, float]) -> MultiBody:
    body = Body(mesh=mesh, color=(*rgb, 1.0), recenter=Recenter.NONE)
    return MultiBody(kind=MultiBodyKind.PASSIVE, bodies=[body])


def _frame(campus: Campus) -> tuple[tuple[float, float], tuple[float, float]]:
    xs = [j.x for j in campus.junctions] + [p[0] for pl in campus.places for p in pl.footprint]
    ys = [j.y for j in campus.junctions] + [p[1] for pl in campus.places for p in pl.footprint]
    return (min(xs) - MARGIN, max(xs) + MARGIN), (min(ys) - MARGIN, max(ys) + MARGIN)


def route_scene(
    campus: Campus, route: Route, start: str, frames: int | None = None
) -> tuple[Environment, Path]:
    """The campus and a route from place ``start`` as an environment, and the traveller's
    path along the route: a frame every :data:`STEP` metres, or ``frames`` frames evenly
    spread (a movie's)."""
    (x0, x1), (y0, y1) = _frame(campus)
    ground = trimesh.creation.box(
        extents=(x1 - x0, y1 - y0, 0.2), transform=_moved((x0 + x1) / 2, (y0 + y1) / 2, -0.15)
    )
    meshes: dict[str, Mesh] = {"ground.g": _mesh(ground)}
    multibodies = [_obstacle("ground.g", (0.85, 0.87, 0.84))]

    kinds = (
        ("roads.g", True, ROAD_WIDTH, ROAD_Z, (0.55, 0.57, 0.6)),
        ("paths.g", False, PATH_WIDTH, PATH_Z, (0.95, 0.95, 0.92)),
    )
    for name, road, width, z, rgb in kinds:
        lines = [campus.way_points(w) for w in campus.ways if (Mode.CAR in w.modes) == road]
        drawn = strips(lines, width, z)
        if drawn is not None:
            meshes[name] = drawn
            multibodies.append(_obstacle(name, rgb))
    # One body for all the places of a colour: a real campus has a thousand buildings, and a
    # body each would cost the page a draw call each.
    placed: dict[tuple[float, float, float], list[Place]] = {}
    for place in campus.places:
        if len(place.footprint) > 2:
            placed.setdefault(PLACE_RGB.get(place.kind, BUILDING_RGB), []).append(place)
    for k, (rgb, places) in enumerate(placed.items()):
        meshes[f"places{k}.g"] = prisms([p.footprint for p in places], [p.height for p in places])
        multibodies.append(_obstacle(f"places{k}.g", rgb))
    track: list[Point] = [campus.junction_by_id[campus.place(start).junction].point]
    for k, leg in enumerate(route.legs):
        points = leg_points(campus, leg.start, leg.steps)
        # Each leg a little above the one before, so that where two meet (their ends
        # overlap by half a width) the later is drawn, without z-fighting.
        drawn = strips([points], ROUTE_WIDTH, ROUTE_LIFT + 0.02 * k)
        if drawn is not None:
            meshes[f"leg{k}.g"] = drawn
            multibodies.append(_obstacle(f"leg{k}.g", MODE_RGB[leg.mode]))
        track += points[1:]
    standing = trimesh.creation.cylinder(radius=2.5, height=4.0, transform=_moved(0, 0, 2.0))
    meshes["traveller.g"] = _mesh(standing)
    traveller = Body(
        mesh="traveller.g",
        color=(0.95, 0.95, 0.98, 1.0),
        base_type=BaseType.PLANAR,
        base_motion=BaseMotion.TRANSLATIONAL,
        recenter=Recenter.NONE,
    )
    multibodies.insert(0, MultiBody(kind=MultiBodyKind.ACTIVE, bodies=[traveller]))
    path = Path(configs={0: along(track, STEP, frames)})
    boundary = Boundary(shape=BoundaryShape.BOX, ranges=[(x0, x1), (y0, y1)])
    return Environment(boundary=boundary, multibodies=multibodies, meshes=meshes), path


def leg_points(campus: Campus, start: int, steps: tuple[Step, ...]) -> list[Point]:
    """The polyline a leg travels, from its start junction."""
    points: list[Point] = [campus.junction_by_id[start].point]
    for step in steps:
        points += campus.way_points(campus.way_by_id[step.way], step.forward)[1:]
    return points


def along(points: list[Point], step: float, count: int | None = None) -> np.ndarray:
    """(T, 2) points every ``step`` metres along a polyline (or ``count`` points evenly
    spread), its ends included."""
    xy = np.asarray(points, np.float64)
    lengths = np.r_[0.0, np.cumsum(np.hypot(*np.diff(xy, axis=0).T))]
    if count is None:
        count = max(2, int(np.ceil(lengths[-1] / step)) + 1)
    at = np.linspace(0.0, lengths[-1], count)
    return np.stack([np.interp(at, lengths, xy[:, 0]), np.interp(at, lengths, xy[:, 1])], axis=1)
