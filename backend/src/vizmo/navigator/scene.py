"""A campus and a route as a Vizmo scene, for the renderer to draw: the ground, the ways as
flat ribbons (roads wide, paths narrow), the buildings' footprints extruded to their heights,
each leg of the route as a ribbon in its mode's colour, and a traveller that follows the
route (its path, so the picture shows its trail and a movie its trip).

Campus metres map to scene units as they are: x east, y north, z up. Meshes are given in
world coordinates (no recentring), every body at the identity.
"""

from __future__ import annotations

import numpy as np
import shapely.geometry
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
from vizmo.navigator.campus import Campus, Mode, PlaceKind, Point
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
ROUTE_LIFT = 0.3
"""How far above the ways the route's ribbons lie, so that they are drawn over them."""
STEP = 5.0
"""Metres between the traveller's frames along the route."""
MARGIN = 20.0


def _mesh(made: object) -> Mesh:
    """A trimesh result as the model's mesh (trimesh's builders are typed loosely)."""
    if not isinstance(made, trimesh.Trimesh):
        raise ValueError("an outline that makes no single mesh")
    return Mesh(vertices=np.asarray(made.vertices), faces=np.asarray(made.faces))


def _moved(x: float, y: float, z: float) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = (x, y, z)
    return matrix


def _extruded(outline: shapely.geometry.Polygon, height: float, z: float = 0.0) -> Mesh:
    return _mesh(trimesh.creation.extrude_polygon(outline, height, transform=_moved(0.0, 0.0, z)))


def ribbon(points: list[Point], width: float, z: float) -> Mesh | None:
    """A flat strip of ``width`` along a polyline, at height ``z`` (its joints mitred by
    shapely's buffer, flat-capped); None for a polyline of no length, which has no strip."""
    line = shapely.geometry.LineString(points)
    outline = line.buffer(width / 2, cap_style="flat", join_style="mitre")
    return None if outline.is_empty else _extruded(outline, 0.05, z)


def prism(footprint: list[Point], height: float) -> Mesh:
    """A footprint extruded to ``height`` (a flat slab for a place without one)."""
    return _extruded(shapely.geometry.Polygon(footprint), max(height, 0.1))


def _obstacle(mesh: str, rgb: tuple[float, float, float]) -> MultiBody:
    body = Body(mesh=mesh, color=(*rgb, 1.0), recenter=Recenter.NONE)
    return MultiBody(kind=MultiBodyKind.PASSIVE, bodies=[body])


def _merged(meshes: list[Mesh]) -> Mesh:
    parts = [trimesh.Trimesh(m.vertices, m.faces, process=False) for m in meshes]
    return _mesh(trimesh.util.concatenate(parts))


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
        ("roads.g", True, ROAD_WIDTH, (0.55, 0.57, 0.6)),
        ("paths.g", False, PATH_WIDTH, (0.95, 0.95, 0.92)),
    )
    for name, road, width, rgb in kinds:
        ribbons = [
            ribbon(campus.way_points(w), width, 0.0)
            for w in campus.ways
            if (Mode.CAR in w.modes) == road
        ]
        found = [r for r in ribbons if r is not None]
        if found:
            meshes[name] = _merged(found)
            multibodies.append(_obstacle(name, rgb))
    for place in campus.places:
        if len(place.footprint) > 2:
            name = f"{place.id}.g"
            meshes[name] = prism(place.footprint, place.height)
            multibodies.append(_obstacle(name, PLACE_RGB.get(place.kind, BUILDING_RGB)))
    track: list[Point] = [campus.junction_by_id[campus.place(start).junction].point]
    for k, leg in enumerate(route.legs):
        points = leg_points(campus, leg.start, leg.steps)
        drawn = ribbon(points, ROUTE_WIDTH, ROUTE_LIFT)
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
