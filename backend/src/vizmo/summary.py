"""What ``vizmo info`` says about a file: its kind and its counts, as JSON-ready dicts."""

from __future__ import annotations

from typing import Any

from vizmo.formats import ompl_problem
from vizmo.model import Environment, Mesh, Path, Problem, QuerySet, Roadmap, robot_layouts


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
        "configurations": path.frame_count,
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


def summarize(model: Environment | Mesh | Roadmap | Path | QuerySet | Problem) -> dict[str, Any]:
    """``kind`` and the counts of a model read from a file."""
    if isinstance(model, Environment):
        return {"kind": "environment", **environment_summary(model)}
    if isinstance(model, Mesh):
        return {"kind": "geometry", **mesh_summary(model)}
    if isinstance(model, Roadmap):
        return {"kind": "roadmap", **roadmap_summary(model)}
    if isinstance(model, Path):
        return {"kind": "path", **path_summary(model)}
    if isinstance(model, QuerySet):
        return {"kind": "query", **query_summary(model)}
    return {"kind": "problem", **problem_summary(model)}
