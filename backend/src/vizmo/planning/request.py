"""What a planner run is asked to do, and what it reports while it runs: plain data, so a
job can carry it to another process (JSON) and print it as a ``vizmo plan`` command."""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import BaseModel, Field

from vizmo.collision.local_planner import RESOLUTION
from vizmo.model import Roadmap

ParamValue = bool | int | float | str


class PlanRequest(BaseModel):
    planner: str = Field(default="PRM", description="a planner of the catalog, any case")
    sampler: str | None = Field(
        default=None,
        description="a valid-state sampler of the catalog (used by the PRM family and "
        "BKPIECE1); None: uniform",
    )
    params: dict[str, ParamValue] = Field(
        default_factory=dict, description="planner parameters, per the planner's schema"
    )
    sampler_params: dict[str, ParamValue] = Field(
        default_factory=dict, description="sampler parameters, per the sampler's schema"
    )
    time_limit: float = Field(default=10.0, gt=0, description="seconds for the whole run")
    seed: int | None = Field(default=None, ge=1, lt=2**32, description="OMPL's random seed")
    resolution: float = Field(
        default=RESOLUTION, gt=0, le=1, description="the local planner's step (fraction)"
    )
    query: int | None = Field(
        default=0,
        ge=0,
        description="which query of the query file; None: every query, on one roadmap",
    )
    simplify: bool = Field(default=True, description="simplify the path after solving")


@dataclass(frozen=True)
class Progress:
    """A report during a run (at least every 0.5 s)."""

    elapsed: float
    nodes: int
    edges: int
    components: int
    collision_checks: int
    snapshot: Roadmap | None = None
    """The roadmap as it stands, when the run takes one (so a viewer can watch it grow)."""
