"""The planner catalog: the geometric planners the OMPL bindings offer, with the parameters
each declares, their defaults, ranges and setters, as plain data a UI or CLI can show.

OMPL's C++ planners declare their parameters in a ``ParamSet`` (name, setter, getter and a
range suggestion ``min:step:max``), but the 2.0 wheel does not bind ``ParamSet``: the names
and values are only readable as the text of ``printSettings()``, and setting one means calling
its setter, whose name does not always follow from the parameter's (``use_k_nearest`` is
``setKNearest`` on RRT*, ``setUseKNearest`` on BIT*, ``setNearestK`` on FMT*). So the table
here is written by hand from the ``declareParam`` calls, and the tests check it against
``printSettings()`` of every planner: a wheel that adds, drops or changes a parameter fails
them.

A few declared parameters cannot be changed (``fixed``): BIT*'s two options that have
no effect any more, and BFMT*'s two whose setters the wheel does not bind. They are listed, as
OMPL reports them, with their fixed value.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Literal

from ompl import geometric as og
from pydantic import BaseModel, ConfigDict, Field

from vizmo.planning.request import ParamValue

ParamType = Literal["float", "int", "bool", "enum"]

JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"


class CatalogError(ValueError):
    """An unknown planner or sampler, or a parameter it does not take or cannot take."""


class ParamSpec(BaseModel):
    """One parameter: its type, default and range (OMPL's range suggestion), and how to set it."""

    model_config = ConfigDict(frozen=True)

    name: str
    type: ParamType
    default: ParamValue
    description: str
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    """The value must exceed ``minimum`` (OMPL rejects 0 for KPIECE's fractions at setup)."""
    step: float | None = None
    """A slider's step (the middle of OMPL's ``min:step:max``)."""
    choices: tuple[str, ...] = ()
    """The values of an ``enum``."""
    setter: str | None = None
    """The planner's method that sets it (None for a sampler's, which the sampler reads)."""
    fixed: bool = False
    """OMPL declares it, but it stays at ``default`` (the description says why)."""
    reported_default: ParamValue | None = None
    """What ``printSettings()`` shows before ``setup()`` when that differs from ``default``
    (PRM reports 0 neighbours until setup picks its default of 10)."""

    def convert(self, value: object) -> ParamValue:
        """The value as this parameter's type: numbers also from strings (a CLI's
        ``key=value``, OMPL's ``printSettings()``), an integer from a whole float, booleans
        also from 0/1 and "true"/"false"/"0"/"1"."""
        return _convert(self, value)

    def coerce(self, value: object) -> ParamValue:
        """The value converted (:meth:`convert`), then checked against the range."""
        out = _convert(self, value)
        self._check_range(out)
        return out

    def _check_range(self, value: ParamValue) -> None:
        if self.type not in ("float", "int"):
            return
        number = float(value)
        if self.minimum is not None:
            if self.exclusive_minimum and number <= self.minimum:
                raise CatalogError(f"{self.name} must be > {self.minimum:g}, got {number:g}")
            if number < self.minimum:
                raise CatalogError(f"{self.name} must be >= {self.minimum:g}, got {number:g}")
        if self.maximum is not None and number > self.maximum:
            raise CatalogError(f"{self.name} must be <= {self.maximum:g}, got {number:g}")

    def value_schema(self) -> dict[str, Any]:
        """The JSON Schema of the parameter's value (``x-step``: the slider step)."""
        out: dict[str, Any] = {"title": self.name, "description": self.description}
        if self.type == "float":
            out["type"] = "number"
        elif self.type == "int":
            out["type"] = "integer"
        elif self.type == "bool":
            out["type"] = "boolean"
        else:
            out["type"] = "string"
            out["enum"] = list(self.choices)
        out["default"] = self.default
        if self.minimum is not None:
            out["exclusiveMinimum" if self.exclusive_minimum else "minimum"] = self.minimum
        if self.maximum is not None:
            out["maximum"] = self.maximum
        if self.step is not None:
            out["x-step"] = self.step
        if self.fixed:
            out["const"] = self.default
            out["readOnly"] = True
        return out


_TRUE = {"true": True, "1": True, "false": False, "0": False}


def _convert(spec: ParamSpec, value: object) -> ParamValue:
    kind = {"float": "a number", "int": "an integer", "bool": "a boolean", "enum": "a string"}
    wrong = CatalogError(f"{spec.name} must be {kind[spec.type]}, got {value!r}")
    if spec.type == "bool":
        if isinstance(value, bool):
            return value
        if isinstance(value, int) and value in (0, 1):
            return bool(value)
        if isinstance(value, str) and value.strip().lower() in _TRUE:
            return _TRUE[value.strip().lower()]
        raise wrong
    if spec.type == "enum":
        if isinstance(value, str):
            for choice in spec.choices:
                if choice.lower() == value.strip().lower():
                    return choice
        raise CatalogError(f"{spec.name} must be one of {list(spec.choices)}, got {value!r}")
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise wrong
    try:
        number = float(value)
    except ValueError:
        raise wrong from None
    if not math.isfinite(number):
        raise CatalogError(f"{spec.name} must be finite, got {value!r}")
    if spec.type == "float":
        return number
    if isinstance(value, int):
        return value
    if not number.is_integer():
        raise wrong
    return int(number)


def json_schema(title: str, description: str, params: Sequence[ParamSpec]) -> dict[str, Any]:
    """A JSON Schema (draft 2020-12) of an object holding any of the parameters."""
    return {
        "$schema": JSON_SCHEMA_DIALECT,
        "title": title,
        "description": description,
        "type": "object",
        "properties": {p.name: p.value_schema() for p in params},
        "additionalProperties": False,
    }


def check_values(
    owner: str, params: Sequence[ParamSpec], values: Mapping[str, object]
) -> dict[str, ParamValue]:
    """``values`` coerced to the parameters' types and checked (in the parameters' order).

    A fixed parameter accepts only its value, so a configuration listing
    every value still passes."""
    known = {p.name: p for p in params}
    for name in values:
        if name not in known:
            expected = f"expected one of {sorted(known)}" if known else "it takes none"
            raise CatalogError(f"{owner} has no parameter {name!r}: {expected}")
    out: dict[str, ParamValue] = {}
    for spec in params:
        if spec.name not in values:
            continue
        value = spec.coerce(values[spec.name])
        if spec.fixed and value != spec.default:
            raise CatalogError(
                f"{owner}'s {spec.name} cannot be changed from {spec.default!r}: {spec.description}"
            )
        out[spec.name] = value
    return out


# --- The parameters, from OMPL's declareParam calls -----------------------------------------


def _suggested(
    name: str, default: float, suggestion: str, setter: str, description: str, *, kind: ParamType
) -> ParamSpec:
    """A number parameter with OMPL's range suggestion ``"min:step:max"`` (or ``"min:max"``)."""
    parts = [float(p) for p in suggestion.split(":")]
    low, high = parts[0], parts[-1]
    step = parts[1] if len(parts) == 3 else (1.0 if kind == "int" else None)
    value: ParamValue = int(default) if kind == "int" else float(default)
    return ParamSpec(
        name=name,
        type=kind,
        default=value,
        minimum=low,
        maximum=high,
        step=step,
        setter=setter,
        description=description,
    )


def _real(name: str, default: float, suggestion: str, setter: str, description: str) -> ParamSpec:
    return _suggested(name, default, suggestion, setter, description, kind="float")


def _count(name: str, default: int, suggestion: str, setter: str, description: str) -> ParamSpec:
    return _suggested(name, default, suggestion, setter, description, kind="int")


def _flag(name: str, default: bool, setter: str | None, description: str) -> ParamSpec:
    """A boolean; without a setter, one fixed at ``default``."""
    return ParamSpec(
        name=name,
        type="bool",
        default=default,
        setter=setter,
        fixed=setter is None,
        description=description,
    )


RANGE = _real(
    "range",
    0.0,
    "0.:1.:10000.",
    "setRange",
    "Longest motion added in one step; 0 picks 20 % of the space's largest extent at setup.",
)
GOAL_BIAS = _real(
    "goal_bias",
    0.05,
    "0.:.05:1.",
    "setGoalBias",
    "Probability of steering towards the goal instead of a random sample.",
)
INTERMEDIATE_STATES = _flag(
    "intermediate_states",
    False,
    "setIntermediateStates",
    "Add the states along each extension to the tree, not only its end.",
)


def _rewire_factor(default: float, high: str) -> ParamSpec:
    return _real(
        "rewire_factor",
        default,
        f"1.0:0.01:{high}",
        "setRewireFactor",
        "Multiplier on the connection radius (or k) of the optimality bound; above 1 keeps "
        "the planner asymptotically optimal.",
    )


def _use_k_nearest(setter: str, name: str = "use_k_nearest") -> ParamSpec:
    return _flag(name, True, setter, "Connect to the k nearest neighbours instead of a radius.")


def _rrtstar_family(ordered: bool, batch: int, *, full: bool) -> list[ParamSpec]:
    """RRT*'s parameters; Informed RRT* and SORRT* keep the ``full=False`` subset (they fix
    the informed options)."""
    out = [
        RANGE,
        GOAL_BIAS,
        _rewire_factor(1.1, "2.0"),
        _use_k_nearest("setKNearest"),
        _flag(
            "delay_collision_checking",
            True,
            "setDelayCC",
            "Sort candidate parents by cost and check motions only until one is valid.",
        ),
    ]
    if full:
        out.append(
            _flag(
                "tree_pruning",
                False,
                "setTreePruning",
                "Prune the vertices that cannot improve the solution when it improves.",
            )
        )
    out.append(
        _real(
            "prune_threshold",
            0.05,
            "0.:.01:1.",
            "setPruneThreshold",
            "Relative improvement of the solution's cost that triggers pruning.",
        )
    )
    if full:
        out += [
            _flag(
                "informed_sampling",
                False,
                "setInformedSampling",
                "Once there is a solution, sample only states that could improve it.",
            ),
            _flag(
                "pruned_measure",
                False,
                "setPrunedMeasure",
                "Base the rewiring radius on the measure of the pruned (informed) set instead "
                "of the whole space (needs informed_sampling and tree_pruning).",
            ),
            _flag(
                "sample_rejection",
                False,
                "setSampleRejection",
                "Reject samples that cannot improve the solution (excludes informed_sampling).",
            ),
            _flag(
                "new_state_rejection",
                False,
                "setNewStateRejection",
                "Reject new states that cannot improve the solution.",
            ),
            _flag(
                "use_admissible_heuristic",
                True,
                "setAdmissibleCostToCome",
                "Prune and reject with an admissible estimate of the cost-to-come instead of "
                "the tree's cost.",
            ),
        ]
    out += [
        _flag(
            "ordered_sampling",
            ordered,
            "setOrderedSampling",
            "Draw samples in batches ordered by their heuristic cost.",
        ),
        _count(
            "ordering_batch_size",
            batch,
            "1:100:1000000",
            "setBatchSize",
            "Samples per batch of ordered sampling.",
        ),
    ]
    if full:
        out.append(
            _flag(
                "focus_search",
                False,
                "setFocusSearch",
                "Focus on improving the solution: informed sampling, tree pruning and new-state "
                "rejection together.",
            )
        )
    out.append(
        _count(
            "number_sampling_attempts",
            100,
            "10:10:100000",
            "setNumSamplingAttempts",
            "Attempts to draw an improving sample before the iteration gives up.",
        )
    )
    return out


def _fmt_family(radius_multiplier: float, k_name: str, heuristics: bool) -> list[ParamSpec]:
    return [
        _count(
            "num_samples",
            1000,
            "10:10:1000000",
            "setNumSamples",
            "Free states sampled before the search.",
        ),
        _real(
            "radius_multiplier",
            radius_multiplier,
            "0.1:0.05:50.",
            "setRadiusMultiplier",
            "Multiplier on the connection radius (or k) of the optimality bound.",
        ),
        _use_k_nearest("setNearestK", k_name),
        _flag("cache_cc", True, "setCacheCC", "Remember the motions found to collide."),
        _flag(
            "heuristics",
            heuristics,
            "setHeuristics",
            "Order the search by cost-to-come plus a cost-to-go heuristic (A*-like).",
        ),
        _flag(
            "extended_fmt",
            True,
            "setExtendedFMT",
            "Sample more states when the search runs out before reaching the goal.",
        ),
    ]


_BORDER_FRACTION = _real(
    "border_fraction",
    0.9,
    "0.:.05:1.",
    "setBorderFraction",
    "Fraction of the expansions made from the border cells of the projection grid.",
)
_FAILED_EXPANSION = _real(
    "failed_expansion_score_factor",
    0.5,
    "0.:.05:1.",
    "setFailedExpansionCellScoreFactor",
    "Factor on a cell's score after an expansion from it fails, in (0, 1].",
).model_copy(update={"exclusive_minimum": True})


def _min_valid_path_fraction(default: float) -> ParamSpec:
    return _real(
        "min_valid_path_fraction",
        default,
        "0.:.05:1.",
        "setMinValidPathFraction",
        "Part of a motion that must be valid for its valid part to be kept, in (0, 1].",
    ).model_copy(update={"exclusive_minimum": True})


_BITSTAR = [
    _rewire_factor(1.1, "3.0"),
    _count(
        "samples_per_batch",
        100,
        "1:1:1000000",
        "setSamplesPerBatch",
        "Samples added to the implicit graph per batch.",
    ),
    _use_k_nearest("setUseKNearest"),
    _flag(
        "use_graph_pruning",
        True,
        "setPruning",
        "Drop the samples and vertices that cannot improve the solution when it improves.",
    ),
    _real(
        "prune_threshold_as_fractional_cost_change",
        0.05,
        "0.0:0.01:1.0",
        "setPruneThresholdFraction",
        "Relative improvement of the solution's cost that triggers pruning.",
    ),
    _flag(
        "delay_rewiring_to_first_solution",
        False,
        None,
        "No effect in OMPL 2.0: rewiring is never delayed.",
    ),
    _flag(
        "use_just_in_time_sampling",
        False,
        "setJustInTimeSampling",
        "Sample only where a nearest-neighbour search needs samples (for unbounded problems).",
    ),
    _flag(
        "drop_unconnected_samples_on_prune",
        False,
        "setDropSamplesOnPrune",
        "Also drop the samples not connected to the tree when pruning.",
    ),
    _flag(
        "stop_on_each_solution_improvement",
        False,
        "setStopOnSolnImprovement",
        "Return after every improvement of the solution.",
    ),
    _flag(
        "use_strict_queue_ordering",
        True,
        None,
        "No effect in OMPL 2.0: the queue is always strictly ordered.",
    ),
    _flag(
        "find_approximate_solutions",
        False,
        "setConsiderApproximateSolutions",
        "Keep the best approximate solution, to return when there is no exact one.",
    ),
]


# --- The planners ------------------------------------------------------------------------


class PlannerSpec(BaseModel):
    """One geometric planner of the bindings."""

    model_config = ConfigDict(frozen=True)

    name: str
    """OMPL's spelling, the class in ``ompl.geometric``."""
    description: str
    optimizing: bool
    """Improves its solution until the time limit (or an objective's cost threshold)."""
    uses_sampler: bool
    """Draws from the valid-state sampler (the others sample states with no validity
    check, so the sampler setting does not change them)."""
    needs_projection: bool
    """Grows over a grid on a projection of the space (the space's default projection)."""
    compound_spaces: bool = True
    """Plans on compound spaces (several robots, or a base with joints)."""
    params: list[ParamSpec] = Field(default_factory=list)
    notes: list[str] = Field(default_factory=list)
    """Known issues of the bindings (OMPL 2.0.1)."""

    def param(self, name: str) -> ParamSpec:
        for spec in self.params:
            if spec.name == name:
                return spec
        raise CatalogError(f"{self.name} has no parameter {name!r}")


_INFORMED = (
    "Rejects compound state spaces (several robots, or a base with joints): OMPL's informed "
    "sampler supports only real vector, SE(2) and SE(3) spaces."
)

_PLANNERS = [
    PlannerSpec(
        name="PRM",
        description="Probabilistic RoadMap (Kavraki et al. 1996): a multi-query roadmap of "
        "valid samples, each joined to its nearest neighbours; stops at the first solution.",
        optimizing=False,
        uses_sampler=True,
        needs_projection=False,
        params=[
            _count(
                "max_nearest_neighbors",
                10,
                "8:1000",
                "setMaxNearestNeighbors",
                "Nearest milestones each new milestone tries to connect to.",
            ).model_copy(update={"reported_default": 0})
        ],
        notes=[
            "Solves in a thread of its own: a Python termination condition deadlocks it, "
            "so stop it with OMPL's timed condition."
        ],
    ),
    PlannerSpec(
        name="PRMstar",
        description="PRM* (Karaman & Frazzoli 2011): PRM connecting each milestone to a number "
        "of neighbours that grows with the roadmap, asymptotically optimal.",
        optimizing=True,
        uses_sampler=True,
        needs_projection=False,
        notes=["Solves in a thread of its own, as PRM does."],
    ),
    PlannerSpec(
        name="RRT",
        description="Rapidly-exploring Random Tree (LaValle 1998): one tree grown from the "
        "start towards random samples.",
        optimizing=False,
        uses_sampler=False,
        needs_projection=False,
        params=[RANGE, GOAL_BIAS, INTERMEDIATE_STATES],
    ),
    PlannerSpec(
        name="RRTConnect",
        description="RRT-Connect (Kuffner & LaValle 2000): trees from the start and the goal, "
        "each extended towards random samples and greedily towards the other.",
        optimizing=False,
        uses_sampler=False,
        needs_projection=False,
        params=[RANGE, INTERMEDIATE_STATES],
    ),
    PlannerSpec(
        name="RRTstar",
        description="RRT* (Karaman & Frazzoli 2011): RRT that rewires its tree through new "
        "states, converging to an optimal path.",
        optimizing=True,
        uses_sampler=False,
        needs_projection=False,
        params=_rrtstar_family(False, 1, full=True),
    ),
    PlannerSpec(
        name="InformedRRTstar",
        description="Informed RRT* (Gammell et al. 2014): RRT* that, once it has a solution, "
        "samples only the ellipsoid of states that could improve it.",
        optimizing=True,
        uses_sampler=False,
        needs_projection=False,
        compound_spaces=False,
        params=_rrtstar_family(False, 1, full=False),
        notes=[_INFORMED],
    ),
    PlannerSpec(
        name="SORRTstar",
        description="Sorted Informed RRT* (Gammell et al. 2018): Informed RRT* that takes its "
        "samples in batches, best heuristic cost first.",
        optimizing=True,
        uses_sampler=False,
        needs_projection=False,
        compound_spaces=False,
        params=_rrtstar_family(True, 100, full=False),
        notes=[_INFORMED],
    ),
    PlannerSpec(
        name="AORRTC",
        description="AORRTC (Wilson et al. 2025): asymptotically optimal RRT-Connect, "
        "searching again in the space of states that could improve the solution.",
        optimizing=True,
        uses_sampler=False,
        needs_projection=False,
        compound_spaces=False,
        notes=[
            _INFORMED,
            "Deleting one that was never setup() crashes the process: set it up before "
            "dropping it.",
            "Declares no parameters (its range is picked at setup).",
        ],
    ),
    PlannerSpec(
        name="BITstar",
        description="Batch Informed Trees (Gammell et al. 2015): searches batches of "
        "informed samples as an implicit random geometric graph, best potential solution "
        "first.",
        optimizing=True,
        uses_sampler=False,
        needs_projection=False,
        compound_spaces=False,
        params=_BITSTAR,
        notes=[
            _INFORMED,
            "Calls itself kBITstar while use_k_nearest is on.",
        ],
    ),
    PlannerSpec(
        name="FMT",
        description="Fast Marching Tree (Janson et al. 2015): samples a fixed number of free "
        "states, then grows a tree through them in order of cost-to-come; asymptotically "
        "optimal in the number of samples.",
        optimizing=False,
        uses_sampler=False,
        needs_projection=False,
        params=_fmt_family(1.1, "use_k_nearest", False),
    ),
    PlannerSpec(
        name="BFMT",
        description="Bidirectional FMT* (Starek et al. 2015): FMT* grown from the start and "
        "the goal until the trees meet.",
        optimizing=False,
        uses_sampler=False,
        needs_projection=False,
        params=[
            *_fmt_family(1.0, "nearest_k", True)[:3],
            _flag(
                "balanced",
                False,
                None,
                "Which tree to expand: the other one each time (on) or the one with the "
                "cheaper frontier (off); the bindings lack its setter (setExploration).",
            ),
            _flag(
                "optimality",
                True,
                None,
                "Stop when the best path is proven (on) or at the first one (off); the "
                "bindings lack its setter (setTermination).",
            ),
            *_fmt_family(1.0, "nearest_k", True)[3:],
        ],
    ),
    PlannerSpec(
        name="KPIECE1",
        description="Kinodynamic Planning by Interior-Exterior Cell Exploration (Sucan & "
        "Kavraki 2009): a tree steered by a grid on a projection of the space, expanded "
        "mostly from the grid's border cells.",
        optimizing=False,
        uses_sampler=False,
        needs_projection=True,
        params=[
            RANGE,
            GOAL_BIAS,
            _BORDER_FRACTION,
            _FAILED_EXPANSION,
            _min_valid_path_fraction(0.2),
        ],
    ),
    PlannerSpec(
        name="BKPIECE1",
        description="Bidirectional KPIECE: trees from the start and the goal on projection "
        "grids, joined where they share a cell.",
        optimizing=False,
        uses_sampler=True,
        needs_projection=True,
        params=[RANGE, _BORDER_FRACTION, _FAILED_EXPANSION, _min_valid_path_fraction(0.5)],
    ),
    PlannerSpec(
        name="LBKPIECE1",
        description="Lazy bidirectional KPIECE: BKPIECE that checks motions only when the "
        "trees join (OMPL's default planner).",
        optimizing=False,
        uses_sampler=False,
        needs_projection=True,
        params=[RANGE, _BORDER_FRACTION, _min_valid_path_fraction(0.5)],
    ),
]

PLANNERS: dict[str, PlannerSpec] = {p.name: p for p in _PLANNERS}
"""The geometric planners of the OMPL 2.0.1 wheel, by OMPL name."""


def planner_spec(name: str) -> PlannerSpec:
    """The planner called ``name``, in any case (``rrtconnect``, ``PRMstar``...)."""
    for key, spec in PLANNERS.items():
        if key.lower() == name.strip().lower():
            return spec
    raise CatalogError(f"unknown planner {name!r}: expected one of {sorted(PLANNERS)}")


def parameter_schema(spec: PlannerSpec) -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of the planner's parameters object."""
    return json_schema(spec.name, spec.description, spec.params)


def _rrtstar_rule(values: Mapping[str, ParamValue]) -> str | None:
    focus = bool(values["focus_search"])  # turns informed sampling and tree pruning on
    informed = bool(values["informed_sampling"]) or focus
    if informed and values["sample_rejection"]:
        return "informed_sampling (or focus_search) and sample_rejection exclude each other"
    if values["pruned_measure"] and not (focus or (informed and values["tree_pruning"])):
        return "pruned_measure needs informed_sampling and tree_pruning (or focus_search)"
    if values["ordered_sampling"] and not (informed or values["sample_rejection"]):
        return "ordered_sampling needs informed_sampling or sample_rejection (or focus_search)"
    return None


def _bitstar_rule(values: Mapping[str, ParamValue]) -> str | None:
    if values["use_just_in_time_sampling"] and values["use_k_nearest"]:
        return "use_just_in_time_sampling needs use_k_nearest off (k-nearest BIT* ignores it)"
    return None


_RULES: dict[str, Callable[[Mapping[str, ParamValue]], str | None]] = {
    "RRTstar": _rrtstar_rule,
    "BITstar": _bitstar_rule,
}
"""Combinations OMPL's setters accept but only log an error for, leaving the planner
configured in a way it does not support."""


def validate_params(spec: PlannerSpec, params: Mapping[str, object]) -> dict[str, ParamValue]:
    """The planner's parameters coerced and checked, raising :class:`CatalogError`: each
    against its type and range, and together against the combinations OMPL does not
    support."""
    values = check_values(spec.name, spec.params, params)
    rule = _RULES.get(spec.name)
    if rule is not None:
        problem = rule({p.name: p.default for p in spec.params} | values)
        if problem is not None:
            raise CatalogError(f"{spec.name}: {problem}")
    return values


def create_planner(name: str, si: Any, params: Mapping[str, object] | None = None) -> Any:
    """A new ``ompl.geometric`` planner on space information ``si`` with ``params`` set
    through their setters, in the table's order (checked first, so nothing is built for a
    wrong one).

    A value equal to the default is not set: the new planner has it already, and a setter
    can change others (RRT*'s ``setFocusSearch(false)`` turns informed sampling and tree
    pruning off), so a form sending every value would undo its own choices.

    An AORRTC must be ``setup()`` before it is dropped (deleting one that never was crashes
    OMPL 2.0.1); it takes no parameters, so this makes no call on it that could fail."""
    spec = planner_spec(name)
    values = validate_params(spec, params or {})
    planner = getattr(og, spec.name)(si)
    for key, value in values.items():
        param = spec.param(key)
        if param.setter is not None and value != param.default:
            getattr(planner, param.setter)(value)
    return planner


_SETTING = re.compile(r"^\s*(\S+)\s*=\s*(.*?)\s*$")


def reported_params(planner: Any) -> dict[str, str]:
    """The planner's declared parameters and their values as OMPL prints them
    (``printSettings()``: doubles to 6 significant digits, booleans as 0/1)."""
    lines = str(planner.printSettings()).splitlines()
    out: dict[str, str] = {}
    for line in lines[1:]:  # the first line: "Declared parameters for planner <name>:"
        match = _SETTING.match(line)
        if match:
            out[match.group(1)] = match.group(2)
    return out
