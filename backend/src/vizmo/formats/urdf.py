"""URDF robots (through yourdfpy) as one active multibody: links are bodies, joints joints.

Our joints place a child at ``to_dh * DH(alpha, a, d, theta) * to_child`` in its parent's
frame and move theta (revolute) or d (prismatic) about or along the local z axis. A URDF
joint places the child link at ``origin * motion(axis, q)``. With ``A`` a rotation taking z
onto the joint axis, ``motion(axis, q) = A * motion(z, q) * A^-1``; so with all DH
parameters zero, ``to_dh = V_parent^-1 * origin * A`` and ``to_child = A^-1 * V_child``,
where ``V`` places a body's frame in its link's frame.

A body's geometry is its link's visuals (its collisions when it has no visual). One mesh file
at unit scale is named as it is, relative to the URDF's folder (``package://`` names are
looked up in the folders above), and its visual origin is the body's ``V``. Anything else
(primitives, scaled meshes, several visuals) is baked into one mesh of the link's frame,
kept in ``environment.meshes`` under the name ``FILE.urdf#LINK``. Mimic joints move on
their own here; floating and planar joints are refused.
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from vizmo.errors import FormatError
from vizmo.formats import env as env_format
from vizmo.formats import opened
from vizmo.formats.mesh import load_mesh
from vizmo.kinematics.rotations import axis_angle_to_matrix, matrix_to_euler
from vizmo.model.arrays import FloatArray
from vizmo.model.environment import (
    BaseMotion,
    BaseType,
    Body,
    Environment,
    Joint,
    JointKind,
    MultiBody,
    MultiBodyKind,
    Range,
    Recenter,
    Transform,
)
from vizmo.model.geometry import Mesh

_JOINT_KINDS = {
    "revolute": JointKind.REVOLUTE,
    "continuous": JointKind.REVOLUTE,
    "prismatic": JointKind.PRISMATIC,
    "fixed": JointKind.NONACTUATED,
}
_SPHERE_SUBDIVISIONS = 2
_CYLINDER_SECTIONS = 24
_MAX_BYTES = 64 * 1024**2


@dataclass
class _Geometry:
    """A body's mesh name, the frame of the body in its link, and a baked mesh if any."""

    name: str
    frame: FloatArray
    baked: Mesh | None = None


class _Source:
    """The URDF file: its name, folder and the line of each link and joint."""

    def __init__(self, path: str) -> None:
        from lxml import etree

        self.file = path
        self.folder = os.path.dirname(os.path.abspath(path))
        opened.note(path)
        try:
            if os.path.getsize(path) > _MAX_BYTES:
                raise FormatError("file too large for a URDF", file=path)
            with open(path, "rb") as handle:
                self.data = handle.read()
        except FileNotFoundError:
            raise FormatError("no such file", file=path) from None
        except IsADirectoryError:
            raise FormatError("is a directory, not a file", file=path) from None
        except (OSError, ValueError) as error:  # ValueError: a NUL in the name
            message = getattr(error, "strerror", None) or error
            raise FormatError(f"cannot read: {message}", file=path) from None
        parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)
        try:
            tree = etree.parse(io.BytesIO(self.data), parser)
        except etree.XMLSyntaxError as error:
            line = error.lineno if error.lineno else None
            raise FormatError(f"not well-formed XML: {error.msg}", file=path, line=line) from None
        dtd = tree.docinfo.internalDTD
        if dtd is not None and any(True for _ in dtd.iterentities()):
            raise FormatError("entity declarations are not allowed in a URDF", file=path)
        root = tree.getroot()
        if root.tag != "robot":
            raise FormatError(
                "not a URDF", file=path, line=root.sourceline, expected="<robot>", found=root.tag
            )
        self.lines: dict[tuple[str, str], int] = {}
        for element in root:
            name = element.get("name") if isinstance(element.tag, str) else None
            if name is not None and element.sourceline is not None:
                self.lines.setdefault((element.tag, name), element.sourceline)

    def error(self, message: str, tag: str, name: str) -> FormatError:
        return FormatError(message, file=self.file, line=self.lines.get((tag, name)))

    def mesh_name(self, filename: str) -> str:
        """A mesh file name of the URDF, relative to the URDF's folder."""
        if filename.startswith("file://"):
            filename = filename[len("file://") :]
        if filename.startswith("package://"):
            package, _, inner = filename[len("package://") :].partition("/")
            folders = [Path(self.folder), *Path(self.folder).parents]
            candidates = [f / inner for f in folders if f.name == package]
            candidates += [f / package / inner for f in folders]
            found = [c for c in candidates if c.is_file()]
            filename = str(found[0] if found else candidates[0])
        return os.path.relpath(os.path.join(self.folder, filename), self.folder)


def read(
    path: str | os.PathLike[str],
    load_geometry: bool = True,
    base_type: BaseType = BaseType.FIXED,
    base_motion: BaseMotion | None = None,
) -> Environment:
    """The robot of a URDF file, its root link the base (``base_type``: fixed by default;
    a planar or volumetric base moves ``base_motion``, rotational unless told)."""
    source = _Source(os.fspath(path))
    import yourdfpy

    try:
        with np.errstate(all="ignore"):  # a NaN origin is refused below, not warned about
            robot = yourdfpy.URDF.load(
                io.BytesIO(source.data), build_scene_graph=False, load_meshes=False
            ).robot
    except Exception as error:
        raise FormatError(f"bad URDF: {error!r}", file=source.file) from None
    try:
        environment = _environment(robot, source, base_type, base_motion)
    except FormatError:
        raise
    except (ValueError, TypeError, IndexError, KeyError, AttributeError) as error:
        # yourdfpy keeps whatever the XML said: values of the wrong shape surface here
        raise FormatError(f"bad URDF: {error}", file=source.file) from None
    if load_geometry:
        env_format.load_geometry(environment)
    return environment


def _environment(
    robot: Any, source: _Source, base_type: BaseType, base_motion: BaseMotion | None
) -> Environment:
    links = {link.name: link for link in robot.links}
    if len(links) != len(robot.links):
        names = [link.name for link in robot.links]
        twice = next(n for n in names if names.count(n) > 1)
        raise source.error(f"two links are named {twice!r}", "link", twice)
    root = _root(robot, links, source)
    order = [root] + [link.name for link in robot.links if link.name != root]
    index = {name: i for i, name in enumerate(order)}
    materials = {m.name: m for m in robot.materials if m.name is not None}
    stem = Path(source.file).name
    environment = Environment(folder=source.folder)
    geometries = {}
    for name in order:
        geometry = _geometry(links[name], f"{stem}#{'_'.join(name.split())}", source)
        geometries[name] = geometry
        if geometry.baked is not None:
            environment.meshes[geometry.name] = geometry.baked
    bodies = [
        _body(links[name], geometries[name], materials, base_type if name == root else None, source)
        for name in order
    ]
    if base_type in (BaseType.PLANAR, BaseType.VOLUMETRIC):
        bodies[0].base_motion = base_motion or BaseMotion.ROTATIONAL
    joints = [_joint(j, index, geometries, source) for j in robot.joints]
    environment.multibodies = [MultiBody(kind=MultiBodyKind.ACTIVE, bodies=bodies, joints=joints)]
    environment._mesh_sources = {
        g.name: (source.file, source.lines.get(("link", n), 1)) for n, g in geometries.items()
    }
    return environment


def _root(robot: Any, links: dict[str, Any], source: _Source) -> str:
    """The one link no joint moves; every joint must join two links, each child once."""
    children: set[str] = set()
    for joint in robot.joints:
        for end in (joint.parent, joint.child):
            if end not in links:
                raise source.error(
                    f"joint {joint.name!r} names no link {end!r}", "joint", joint.name
                )
        if joint.child in children:
            raise source.error(
                f"link {joint.child!r} is the child of two joints", "joint", joint.name
            )
        children.add(joint.child)
    roots = [name for name in links if name not in children]
    if len(roots) != 1:
        found = ", ".join(roots) if roots else "none (the joints form a loop)"
        raise FormatError(f"a URDF robot has one root link, found {found}", file=source.file)
    parent_of = {j.child: j.parent for j in robot.joints}
    for name in links:
        seen = set()
        while name in parent_of:
            if name in seen:
                raise source.error("the joints form a loop", "link", name)
            seen.add(name)
            name = parent_of[name]
    return roots[0]


def _matrix(origin: npt.ArrayLike | None, source: _Source, tag: str, name: str) -> FloatArray:
    """The 4x4 matrix of an ``<origin>`` of the link or joint ``name``."""
    matrix = np.eye(4) if origin is None else np.asarray(origin, dtype=np.float64)
    if matrix.shape != (4, 4) or not np.isfinite(matrix).all():
        raise source.error(f"{tag} {name!r}: an origin's xyz and rpy are finite", tag, name)
    return matrix


def _finite(values: npt.ArrayLike, source: _Source, tag: str, name: str, what: str) -> None:
    array = np.asarray(values, dtype=np.float64)
    if not np.isfinite(array).all() or (array < 0).any():
        raise source.error(f"{tag} {name!r}: bad {what}", tag, name)


def _transform(matrix: FloatArray) -> Transform:
    x, y, z = (float(v) for v in matrix[:3, 3])
    rx, ry, rz = (float(v) for v in matrix_to_euler(matrix[:3, :3]))
    return Transform(position=(x, y, z), rotation=(rx, ry, rz))


def _geometry(link: Any, baked_name: str, source: _Source) -> _Geometry:
    elements = list(link.visuals) or list(link.collisions)
    if len(elements) == 1:
        shape = elements[0].geometry
        mesh = shape.mesh if shape is not None else None
        if mesh is not None and mesh.filename and _unit(mesh.scale):
            frame = _matrix(elements[0].origin, source, "link", link.name)
            return _Geometry(source.mesh_name(mesh.filename), frame)
    parts = [_part(e, source, link.name) for e in elements]
    vertices = [p.vertices for p in parts]
    offsets = np.cumsum([0] + [len(v) for v in vertices], dtype=np.int64)[:-1]
    faces = [p.faces + o for p, o in zip(parts, offsets, strict=True)]
    baked = Mesh(
        vertices=np.concatenate(vertices) if vertices else np.zeros((0, 3)),
        faces=np.concatenate(faces) if faces else np.zeros((0, 3), np.int64),
    )
    return _Geometry(baked_name, np.eye(4), baked)


def _unit(scale: Any) -> bool:
    return scale is None or bool(np.all(np.asarray(scale, dtype=np.float64) == 1.0))


def _part(element: Any, source: _Source, link: str) -> Mesh:
    """One visual or collision element as a mesh in its link's frame."""
    import trimesh

    shape = element.geometry
    origin = _matrix(element.origin, source, "link", link)
    if shape is None:
        raise source.error(f"link {link!r} has a visual without geometry", "link", link)
    if shape.box is not None:
        size = np.asarray(shape.box.size, dtype=np.float64)
        _finite(size, source, "link", link, "box size")
        if size.shape != (3,):
            raise source.error(f"link {link!r}: a box size is three numbers", "link", link)
        made = trimesh.creation.box(extents=size)
    elif shape.cylinder is not None:
        _finite([shape.cylinder.radius, shape.cylinder.length], source, "link", link, "cylinder")
        made = trimesh.creation.cylinder(
            radius=shape.cylinder.radius,
            height=shape.cylinder.length,
            sections=_CYLINDER_SECTIONS,
        )
    elif shape.sphere is not None:
        _finite(shape.sphere.radius, source, "link", link, "sphere radius")
        made = trimesh.creation.icosphere(_SPHERE_SUBDIVISIONS, radius=shape.sphere.radius)
    else:
        name = source.mesh_name(shape.mesh.filename or "")
        try:
            loaded = load_mesh(os.path.join(source.folder, name))
        except FormatError as error:
            raise source.error(f"link {link!r}: {error}", "link", link) from error
        scale = 1.0 if shape.mesh.scale is None else np.asarray(shape.mesh.scale, np.float64)
        _finite(scale, source, "link", link, "mesh scale")
        return _placed(loaded.vertices * scale, loaded.faces, origin)
    return _placed(
        np.asarray(made.vertices, np.float64),
        np.asarray(made.faces, np.int64),
        origin,
    )


def _placed(vertices: FloatArray, faces: npt.NDArray[np.int64], m: FloatArray) -> Mesh:
    return Mesh(vertices=vertices @ m[:3, :3].T + m[:3, 3], faces=faces)


def _body(
    link: Any,
    geometry: _Geometry,
    materials: dict[str, Any],
    base: BaseType | None,
    source: _Source,
) -> Body:
    body = Body(
        mesh=geometry.name,
        color=_color(link, materials, source),
        recenter=Recenter.NONE,
        base_type=base if base is not None else BaseType.JOINT,
    )
    if base is BaseType.FIXED:
        body.transform = _transform(geometry.frame)
    inertial = link.inertial
    if inertial is not None and inertial.mass is not None:
        _finite(inertial.mass, source, "link", link.name, "mass")
        body.mass = float(inertial.mass)
    return body


def _color(
    link: Any, materials: dict[str, Any], source: _Source
) -> tuple[float, float, float, float] | None:
    for visual in link.visuals:
        material = visual.material
        if material is None:
            continue
        color = material.color
        if color is None and material.name in materials:
            color = materials[material.name].color
        if color is not None:
            rgba = np.asarray(color.rgba, np.float64).ravel()
            _finite(rgba, source, "link", link.name, "colour")
            if rgba.shape != (4,):
                raise source.error(f"link {link.name!r}: rgba is four numbers", "link", link.name)
            r, g, b, a = (float(v) for v in rgba)
            return (r, g, b, a)
    return None


def _axis_frame(axis: npt.ArrayLike, source: _Source, joint: str) -> FloatArray:
    """A rotation (4x4) taking z onto the unit ``axis``."""
    k = np.asarray(axis, dtype=np.float64).ravel()
    norm = float(np.linalg.norm(k)) if k.shape == (3,) else 0.0
    if not np.isfinite(norm) or norm == 0.0:
        raise source.error(f"joint {joint!r} has no axis direction", "joint", joint)
    k = k / norm
    frame = np.eye(4)
    if k[2] < 1.0:
        turn = np.cross([0.0, 0.0, 1.0], k)
        angle = float(np.arctan2(np.linalg.norm(turn), k[2]))
        frame[:3, :3] = axis_angle_to_matrix(
            turn if np.any(turn) else np.array([1.0, 0.0, 0.0]), angle
        )
    return frame


def _joint(
    joint: Any, index: dict[str, int], geometries: dict[str, _Geometry], source: _Source
) -> Joint:
    name = joint.name
    kind = _JOINT_KINDS.get(joint.type or "")
    if kind is None:
        raise source.error(
            f"joint {name!r}: {joint.type!r} joints are not supported"
            " (revolute, continuous, prismatic and fixed are)",
            "joint",
            name,
        )
    parent, child = joint.parent, joint.child
    axis = np.eye(4) if kind is JointKind.NONACTUATED else _axis_frame(joint.axis, source, name)
    origin = _matrix(joint.origin, source, "joint", name)
    to_dh = np.linalg.inv(geometries[parent].frame) @ origin @ axis
    to_child = axis.T @ geometries[child].frame
    return Joint(
        parent=index[parent],
        child=index[child],
        kind=kind,
        limits=_limits(joint, kind, source),
        to_dh=_transform(to_dh),
        to_child=_transform(to_child),
    )


def _limits(joint: Any, kind: JointKind, source: _Source) -> list[Range]:
    limit = joint.limit
    lower = None if limit is None else limit.lower
    upper = None if limit is None else limit.upper
    if kind is JointKind.NONACTUATED:
        return []
    if joint.type == "continuous" or lower is None or upper is None:
        return [(-np.pi, np.pi)] if kind is JointKind.REVOLUTE else []
    low, high = float(lower), float(upper)
    if not (np.isfinite(low) and np.isfinite(high) and low <= high):
        raise source.error(f"joint {joint.name!r} has a bad limit", "joint", joint.name)
    return [(low, high)]
