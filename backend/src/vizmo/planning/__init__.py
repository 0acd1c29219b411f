"""Motion planning with OMPL: state spaces of our robots, and planner runs on our problems."""

from vizmo.planning.run import PlanningError, PlanResult, plan, planner_names
from vizmo.planning.space import Component, ComponentKind, PlanningSpace, SpaceError

__all__ = [
    "Component",
    "ComponentKind",
    "PlanResult",
    "PlanningError",
    "PlanningSpace",
    "SpaceError",
    "plan",
    "planner_names",
]
