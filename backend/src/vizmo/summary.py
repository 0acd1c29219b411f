"""What ``vizmo info`` says about a file: its kind and its counts, as JSON-ready dicts."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from vizmo.formats import ompl_problem
from vizmo.model import (
    CameraView,
    Environment,
    Mesh,
    Path,
    Problem,
    QuerySet,
    RegionSet,
    RegionType,
    Replay,
    ReplayOp,
    Roadmap,
    Skeleton,
    SketchSet,
    XmlProblem,
    robot_layouts,
)
from vizmo.model.replay import replay_state


def environment_summary(environment: Environment) -> dict[str, Any]:
    boundary = environment.boundary
    return {
        "multibodies": len(environment.multibodies),
        "robots": len(environment.robots),
        "obstacles": len(environment.obstacles),
        "bodies": environment.body_count,
        "dofs": [layout.size for layout in robot_layouts(environment)],
        "boundary": None if boundary is None else boundary.model_dump(mode="json"),
        "meshes": len(environment.meshes),
    }


def mesh_summary(mesh: Mesh) -> dict[str, Any]:
    return {
        "vertices": len(mesh.vertices),
        "triangles": len(mesh.faces),
        "bounds": mesh.bounds.tolist(),
    }


def roadmap_summary(roadmap: Roadmap) -> dict[str, Any]:
    return {
        "robot": roadmap.robot,
        "nodes": roadmap.node_count,
        "edges": roadmap.edge_count,
        "directed_edges": len(roadmap.edges),
        "connected_components": roadmap.component_count,
        "dof_count": roadmap.dof_count,
        "env_file": roadmap.env_file,
    }


def path_summary(path: Path) -> dict[str, Any]:
    return {
        "variant": path.variant.value,
        "robots": len(path.configs),
        "configurations": path.model_copy(update={"obstacles": {}}).frame_count,
        "moving_obstacles": len(path.obstacles),
        "frames": path.frame_count,
    }


def query_summary(queries: QuerySet) -> dict[str, Any]:
    robots = sorted({r for q in queries.queries for r in q.waypoints})
    return {
        "queries": len(queries.queries),
        "robots": len(robots),
        "configurations": queries.configuration_count,
    }


def problem_summary(problem: Problem) -> dict[str, Any]:
    environment, queries = ompl_problem.problem_to_environment(problem)
    return {
        "name": problem.name,
        "dimension": 3 if problem.is_3d else 2,
        **environment_summary(environment),
        "queries": len(queries.queries),
        "configurations": queries.configuration_count,
    }


def xml_problem_summary(problem: XmlProblem) -> dict[str, Any]:
    return {
        "style": problem.style.value,
        **environment_summary(problem.environment),
        "labels": [m.label for m in problem.environment.robots],
        "queries": len(problem.queries.queries),
        "configurations": problem.queries.configuration_count,
        "solvers": [
            {"strategy": s.strategy, "seed": s.seed, "base_filename": s.base_filename}
            for s in problem.solvers
        ],
    }


def replay_summary(debug: Replay) -> dict[str, Any]:
    final = replay_state(debug)
    return {
        "commands": len(debug.commands),
        "indexed": debug.indexed,
        "nodes_added": debug.count(ReplayOp.ADD_NODE),
        "edges_added": debug.count(ReplayOp.ADD_EDGE),
        "temporary_cfgs": debug.count(ReplayOp.ADD_TEMP_CFG),
        "comments": debug.count(ReplayOp.COMMENT),
        "regions_added": debug.count(ReplayOp.ADD_REGION),
        "queries": debug.count(ReplayOp.QUERY),
        "final_nodes": len(final.nodes),
        "final_edges": len(final.edges),
        "problems": len(final.problems),
    }


def regions_summary(found: RegionSet) -> dict[str, Any]:
    return {
        "regions": len(found.regions),
        "attract": found.count(RegionType.ATTRACT),
        "avoid": found.count(RegionType.AVOID),
        "non_commit": found.count(RegionType.NON_COMMIT),
    }


def sketch_summary(found: SketchSet) -> dict[str, Any]:
    return {
        "format": found.format.value,
        "paths": len(found.paths),
        "points": found.point_count,
    }


def camera_summary(view: CameraView) -> dict[str, Any]:
    return {"eye": list(view.eye), "at": list(view.at), "up": list(view.up)}


def skeleton_summary(graph: Skeleton) -> dict[str, Any]:
    return {
        "vertices": graph.vertex_count,
        "edges": graph.edge_count,
        "intermediate_points": len(graph.intermediates),
    }


SUMMARIES: list[tuple[type, str, Callable[[Any], dict[str, Any]]]] = [
    (Environment, "environment", environment_summary),
    (Mesh, "geometry", mesh_summary),
    (Roadmap, "roadmap", roadmap_summary),
    (Path, "path", path_summary),
    (QuerySet, "query", query_summary),
    (Problem, "problem", problem_summary),
    (XmlProblem, "problem", xml_problem_summary),
    (Replay, "replay", replay_summary),
    (RegionSet, "regions", regions_summary),
    (SketchSet, "sketch", sketch_summary),
    (CameraView, "camera", camera_summary),
    (Skeleton, "skeleton", skeleton_summary),
]


def summarize(model: object) -> dict[str, Any]:
    """``kind`` and the counts of a model read from a file."""
    for model_type, kind, summary in SUMMARIES:
        if isinstance(model, model_type):
            return {"kind": kind, **summary(model)}
    raise TypeError(f"no summary for {type(model).__name__}")
