"""Computations on a workspace's environment, for batches of configurations: forward
kinematics (body matrices), validity (colliding pairs), edge validity by the local planner,
and clearance. The environment and its collision world are loaded once and cached, so a
call while a user drags costs the computation and little else (see bench/bench_api.py)."""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from fastapi import APIRouter, Depends
from pydantic import BaseModel, Field

from vizmo.api import drafts
from vizmo.api import workspace_files as loaded
from vizmo.api.auth import ViewerDep
from vizmo.api.problems import ApiError
from vizmo.api.services import Services, get_services
from vizmo.collision import check_batch, check_edges
from vizmo.collision.clearance import clearance
from vizmo.collision.local_planner import RESOLUTION
from vizmo.model import Environment, MultiBody
from vizmo.model.arrays import FloatArray
from vizmo.model.dofs import dof_layout
from vizmo.scene.positions import posed_bodies

router = APIRouter(prefix="/workspaces/{workspace_id}/compute", tags=["compute"])
ServicesDep = Annotated[Services, Depends(get_services)]
MAX_BATCH = 100_000
Rows = list[list[float]]


class Configurations(BaseModel):
    env: str = Field(description="the environment (or problem) file in the workspace")
    robots: dict[int, Rows] = Field(
        description="robot index -> N configurations (each in the robot's DOF layout)"
    )
    obstacles: dict[int, Rows] = Field(
        default_factory=dict, description="moving obstacle index -> N configurations"
    )


class KinematicsResponse(BaseModel):
    bodies: list[str] = Field(description="the posed bodies, named as in the scene document")
    matrices: list[list[list[float]]] = Field(
        description="per configuration, per body: 16 numbers, column-major (three.js order)"
    )


class OverlaidConfigurations(Configurations):
    multibodies: dict[int, MultiBody] = Field(
        default_factory=dict,
        description="multibody index -> a multibody in place of the environment's (an "
        "obstacle being dragged, say), for this computation only",
    )


class CollisionRequest(OverlaidConfigurations):
    names: bool = Field(default=True, description="name the colliding pairs")


class CollisionResponse(BaseModel):
    valid: list[bool]
    collisions: list[list[tuple[str, str]]] | None = Field(
        description="per configuration its colliding pairs (robot part, other part)"
    )


class EdgesRequest(BaseModel):
    env: str
    starts: dict[int, Rows] = Field(description="robot index -> E edge start configurations")
    goals: dict[int, Rows] = Field(description="robot index -> E edge end configurations")
    resolution: float = Field(default=RESOLUTION, gt=0, le=1)


class EdgesResponse(BaseModel):
    valid: list[bool]
    steps: list[int] = Field(description="equal steps each edge was split into")
    first_invalid: list[float | None] = Field(
        description="where along the edge (0..1) the first invalid point is"
    )


class ClearanceResponse(BaseModel):
    distance: list[float | None] = Field(description="None when there is nothing to measure")
    points: list[list[list[float]] | None] = Field(
        description="the closest point on the robot, then on the obstacle"
    )
    pairs: list[tuple[str, str] | None]


def _matrix(
    environment: Environment,
    rows: dict[int, Rows],
    *,
    obstacles: bool,
    where: str,
    size: int | None = None,
) -> tuple[dict[int, FloatArray], int]:
    """Validated (N, D) arrays: every index exists, every row has the multibody's DOF count
    and finite values, every array the same N."""
    pool = environment.obstacle_indices if obstacles else environment.robot_indices
    out: dict[int, FloatArray] = {}
    for k, configs in rows.items():
        if not 0 <= k < len(pool):
            what = "obstacle" if obstacles else "robot"
            raise ApiError(422, "invalid", f"{where}: there is no {what} {k}")
        multibody = environment.multibodies[pool[k]]
        if obstacles and not multibody.moving:
            raise ApiError(422, "invalid", f"{where}: obstacle {k} is not moving")
        width = dof_layout(multibody, environment.boundary).size
        bad = next((i for i, row in enumerate(configs) if len(row) != width), None)
        if bad is not None:
            raise ApiError(
                422,
                "invalid",
                f"{where}.{k}: configuration {bad} has {len(configs[bad])} values; "
                f"it needs {width}",
            )
        array = np.asarray(configs, np.float64).reshape(len(configs), width)
        if not np.isfinite(array).all():
            raise ApiError(422, "invalid", f"{where}.{k}: values must be finite numbers")
        if size is not None and len(array) != size:
            raise ApiError(
                422, "invalid", f"{where}.{k}: {len(array)} configurations; expected {size}"
            )
        size = len(array)
        out[k] = array
    if size is None or size == 0:
        raise ApiError(422, "invalid", f"{where}: give at least one configuration")
    if size > MAX_BATCH:
        raise ApiError(413, "too_large", f"at most {MAX_BATCH} configurations per call")
    return out, size


def _posed(
    environment: Environment, body: Configurations
) -> tuple[dict[int, FloatArray], dict[int, FloatArray]]:
    """The validated robot and moving-obstacle configurations of a request."""
    robots, size = _matrix(environment, body.robots, obstacles=False, where="robots")
    if not body.obstacles:
        return robots, {}
    moving, _ = _matrix(environment, body.obstacles, obstacles=True, where="obstacles", size=size)
    return robots, moving


def _environment(services: Services, workspace_id: str, env: str) -> loaded.LoadedEnvironment:
    """The environment, with its unsaved edits if it has any."""
    return drafts.environment(services, loaded.checkout(services, workspace_id), env)


@router.post("/kinematics", summary="Body matrices of configurations (forward kinematics)")
def kinematics(
    body: Configurations, access: ViewerDep, services: ServicesDep
) -> KinematicsResponse:
    env = _environment(services, access.workspace.id, body.env)
    environment = env.environment
    robots, moving = _posed(environment, body)
    names, columns = posed_bodies(environment, robots, moving)
    return KinematicsResponse(bodies=names, matrices=columns.tolist())


@router.post("/collision", summary="Validity of configurations, with the colliding pairs")
def collision(
    body: CollisionRequest, access: ViewerDep, services: ServicesDep
) -> CollisionResponse:
    env = drafts.overlaid(_environment(services, access.workspace.id, body.env), body.multibodies)
    robots, moving = _posed(env.environment, body)
    with env.lock:
        result = check_batch(env.world, robots, moving, names=body.names)
    return CollisionResponse(valid=result.valid.tolist(), collisions=result.collisions)


@router.post("/edges", summary="Validity of straight-line edges by the local planner")
def edges(body: EdgesRequest, access: ViewerDep, services: ServicesDep) -> EdgesResponse:
    env = _environment(services, access.workspace.id, body.env)
    starts, size = _matrix(env.environment, body.starts, obstacles=False, where="starts")
    goals, _ = _matrix(env.environment, body.goals, obstacles=False, where="goals", size=size)
    if set(starts) != set(goals):
        raise ApiError(422, "invalid", "starts and goals must give the same robots")
    with env.lock:
        result = check_edges(env.world, starts, goals, body.resolution)
    first = [None if math.isnan(t) else float(t) for t in result.first_invalid.tolist()]
    return EdgesResponse(
        valid=result.valid.tolist(), steps=result.steps.tolist(), first_invalid=first
    )


@router.post("/clearance", summary="Distance from the robots to the nearest obstacle")
def clearance_of(
    body: OverlaidConfigurations, access: ViewerDep, services: ServicesDep
) -> ClearanceResponse:
    env = drafts.overlaid(_environment(services, access.workspace.id, body.env), body.multibodies)
    robots, moving = _posed(env.environment, body)
    with env.lock:
        result = clearance(env.world, robots, moving)
    finite = np.isfinite(result.distance)
    return ClearanceResponse(
        distance=[float(d) if ok else None for d, ok in zip(result.distance, finite, strict=True)],
        points=[p.tolist() if ok else None for p, ok in zip(result.points, finite, strict=True)],
        pairs=result.pairs,
    )
