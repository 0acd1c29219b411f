"""The planner catalog: every planner and valid-state sampler a job can use, with the JSON
Schema of its parameters (what a UI builds its widgets from)."""

from __future__ import annotations

from functools import cache
from typing import Any

from fastapi import APIRouter
from pydantic import BaseModel, Field

from vizmo.api.auth import CallerDep
from vizmo.planning.catalog import PLANNERS, parameter_schema
from vizmo.planning.samplers import SAMPLERS, sampler_schema

router = APIRouter(tags=["planners"])


class PlannerOut(BaseModel):
    name: str = Field(description="OMPL's name; a job's request.planner (any case)")
    description: str
    optimizing: bool = Field(description="improves its solution until the time limit")
    uses_sampler: bool = Field(description="draws from the valid-state sampler")
    schema_: dict[str, Any] = Field(
        alias="schema",
        serialization_alias="schema",
        description="JSON Schema (2020-12) of request.params",
    )


class SamplerOut(BaseModel):
    name: str = Field(description="a job's request.sampler")
    description: str
    schema_: dict[str, Any] = Field(
        alias="schema",
        serialization_alias="schema",
        description="JSON Schema (2020-12) of request.sampler_params",
    )


class Catalog(BaseModel):
    planners: list[PlannerOut]
    samplers: list[SamplerOut]


@cache
def catalog() -> Catalog:
    return Catalog(
        planners=[
            PlannerOut(
                name=spec.name,
                description=spec.description,
                optimizing=spec.optimizing,
                uses_sampler=spec.uses_sampler,
                schema=parameter_schema(spec),
            )
            for spec in PLANNERS.values()
        ],
        samplers=[
            SamplerOut(name=spec.name, description=spec.description, schema=sampler_schema(spec))
            for spec in SAMPLERS.values()
        ],
    )


@router.get("/planners", summary="The planners and samplers, with their parameters' schemas")
async def list_planners(_caller: CallerDep) -> Catalog:
    return catalog()
