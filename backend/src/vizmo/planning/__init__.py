"""Motion planning with OMPL: state spaces of our robots, the planner and sampler catalog,
planner runs on our problems (and our Lazy PRM), and their output files."""

from vizmo.planning.request import PlanRequest, Progress
from vizmo.planning.run import (
    PlanningError,
    PlanResult,
    QueryOutcome,
    find_planner,
    plan,
    plan_request,
    planner_names,
    planner_specs,
)
from vizmo.planning.space import Component, ComponentKind, PlanningSpace, SpaceError

__all__ = [
    "Component",
    "ComponentKind",
    "PlanRequest",
    "PlanResult",
    "PlanningError",
    "PlanningSpace",
    "Progress",
    "QueryOutcome",
    "SpaceError",
    "find_planner",
    "plan",
    "plan_request",
    "planner_names",
    "planner_specs",
]
