"""The planner catalog against OMPL itself: every bound planner is listed, with the parameter
names and defaults its ``printSettings()`` reports, and each parameter set through the
catalog's setter is reported back. Also the JSON Schemas and the validation errors."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import jsonschema
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from vizmo.planning.catalog import (
    PLANNERS,
    CatalogError,
    ParamSpec,
    PlannerSpec,
    create_planner,
    json_schema,
    parameter_schema,
    planner_spec,
    reported_params,
    validate_params,
)
from vizmo.planning.request import ParamValue

PREREQUISITES: dict[tuple[str, str], dict[str, ParamValue]] = {
    ("RRTstar", "pruned_measure"): {"informed_sampling": True, "tree_pruning": True},
    ("RRTstar", "ordered_sampling"): {"informed_sampling": True},
    ("BITstar", "use_just_in_time_sampling"): {"use_k_nearest": False},
}
"""What a parameter needs set alongside it to take effect (see the catalog's rules)."""


@pytest.fixture(scope="module")
def si() -> Iterator[Any]:
    """Space information of a bounded SE(2) space, every state valid."""
    ou.setLogLevel(ou.LOG_ERROR)  # BIT*'s two no-effect options warn on every read
    space = ob.SE2StateSpace()
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(-1.0)
    bounds.setHigh(1.0)
    space.setBounds(bounds)
    info = ob.SpaceInformation(space)
    info.setStateValidityChecker(lambda state: True)
    info.setup()
    yield info
    ou.setLogLevel(ou.LOG_WARN)


def release(planner: Any, si: Any) -> None:
    """Set an AORRTC up, which it must be before it is deleted (OMPL 2.0.1 crashes otherwise)."""
    if planner.getName() == "AORRTC":
        planner.setProblemDefinition(ob.ProblemDefinition(si))
        planner.setup()


def reported_value(spec: ParamSpec, text: str) -> ParamValue:
    return spec.convert(text)


def expected(value: ParamValue) -> Any:
    """OMPL prints doubles to 6 significant digits."""
    return pytest.approx(value, rel=1e-5) if isinstance(value, float) else value


def other_value(spec: ParamSpec) -> ParamValue:
    """A valid value other than the default."""
    if spec.type == "bool":
        return not spec.default
    assert spec.step is not None and spec.maximum is not None
    value = float(spec.default) + spec.step * 3
    if value > spec.maximum:
        value = float(spec.default) - spec.step * 3
    return int(value) if spec.type == "int" else value


def test_the_catalog_lists_the_planners_the_bindings_bind() -> None:
    bound = {
        name
        for name in dir(og)
        if isinstance(getattr(og, name), type) and issubclass(getattr(og, name), ob.Planner)
    }
    assert set(PLANNERS) == bound
    assert len(PLANNERS) == 14


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_names_and_defaults_are_those_ompl_reports(name: str, si: Any) -> None:
    spec = PLANNERS[name]
    planner = create_planner(name, si)
    reported = reported_params(planner)
    release(planner, si)
    assert set(reported) == {p.name for p in spec.params}
    for param in spec.params:
        default = param.default if param.reported_default is None else param.reported_default
        assert reported_value(param, reported[param.name]) == expected(default), param.name


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_each_parameter_set_is_reported_back(name: str, si: Any) -> None:
    spec = PLANNERS[name]
    for param in spec.params:
        if param.fixed:
            continue
        value = other_value(param)
        params = {**PREREQUISITES.get((name, param.name), {}), param.name: value}
        reported = reported_params(create_planner(name, si, params))
        assert reported_value(param, reported[param.name]) == expected(value), param.name


def test_defaults_are_not_set_again(si: Any) -> None:
    """A form sends every value; setFocusSearch(false) would turn informed sampling off."""
    everything = {p.name: p.default for p in PLANNERS["RRTstar"].params}
    planner = create_planner("RRTstar", si, {**everything, "informed_sampling": True})
    assert reported_params(planner)["informed_sampling"] == "1"


def test_prm_picks_its_default_neighbours_at_setup(si: Any) -> None:
    planner = create_planner("PRM", si)
    planner.setup()
    assert reported_params(planner) == {"max_nearest_neighbors": "10"}


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_every_setter_is_bound_and_every_default_in_range(name: str) -> None:
    cls = getattr(og, name)
    for param in PLANNERS[name].params:
        if not param.fixed:
            assert param.setter is not None and callable(getattr(cls, param.setter)), param.name
        assert param.coerce(param.default) == param.default


def test_setters_whose_names_differ() -> None:
    assert PLANNERS["RRTstar"].param("use_k_nearest").setter == "setKNearest"
    assert PLANNERS["BITstar"].param("use_k_nearest").setter == "setUseKNearest"
    assert PLANNERS["FMT"].param("use_k_nearest").setter == "setNearestK"
    assert PLANNERS["BFMT"].param("nearest_k").setter == "setNearestK"
    assert PLANNERS["BITstar"].param("use_graph_pruning").setter == "setPruning"
    kpiece = PLANNERS["KPIECE1"].param("failed_expansion_score_factor")
    assert kpiece.setter == "setFailedExpansionCellScoreFactor"
    assert PLANNERS["RRTstar"].param("rewire_factor").maximum == 2.0
    assert PLANNERS["BITstar"].param("rewire_factor").maximum == 3.0


def test_the_planner_properties() -> None:
    assert {n for n, p in PLANNERS.items() if p.uses_sampler} == {"PRM", "PRMstar", "BKPIECE1"}
    projected = {n for n, p in PLANNERS.items() if p.needs_projection}
    assert projected == {"KPIECE1", "BKPIECE1", "LBKPIECE1"}
    informed = {n for n, p in PLANNERS.items() if not p.compound_spaces}
    assert informed == {"BITstar", "InformedRRTstar", "SORRTstar", "AORRTC"}
    assert all(PLANNERS[n].notes for n in informed)
    optimizing = {n for n, p in PLANNERS.items() if p.optimizing}
    assert optimizing == {"PRMstar", "RRTstar", "InformedRRTstar", "SORRTstar", "AORRTC", "BITstar"}
    assert all(p.description for p in PLANNERS.values())


def test_planner_names_in_any_case() -> None:
    assert planner_spec("rrtconnect").name == "RRTConnect"
    assert planner_spec(" PRMSTAR ").name == "PRMstar"
    with pytest.raises(CatalogError, match=r"unknown planner 'EST': expected one of \[.*'PRM'"):
        planner_spec("EST")


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_parameter_schemas_are_valid(name: str) -> None:
    spec = PLANNERS[name]
    schema = parameter_schema(spec)
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    assert schema["additionalProperties"] is False
    assert list(schema["properties"]) == [p.name for p in spec.params]
    validator.validate({p.name: p.default for p in spec.params})
    assert not validator.is_valid({"no_such_parameter": 1})
    for param in spec.params:
        if param.fixed:
            assert not validator.is_valid({param.name: not param.default})
        elif param.maximum is not None:
            assert not validator.is_valid({param.name: param.maximum + 1})


def test_a_parameter_schema() -> None:
    properties = parameter_schema(planner_spec("RRT"))["properties"]
    assert properties["range"] == {
        "title": "range",
        "description": PLANNERS["RRT"].param("range").description,
        "type": "number",
        "default": 0.0,
        "minimum": 0.0,
        "maximum": 10000.0,
        "x-step": 1.0,
    }
    assert properties["intermediate_states"]["type"] == "boolean"
    prm = parameter_schema(planner_spec("PRM"))["properties"]["max_nearest_neighbors"]
    assert (prm["type"], prm["default"], prm["minimum"], prm["maximum"]) == ("integer", 10, 8, 1000)
    kpiece = parameter_schema(planner_spec("KPIECE1"))["properties"]
    assert kpiece["min_valid_path_fraction"]["exclusiveMinimum"] == 0.0
    assert "minimum" not in kpiece["min_valid_path_fraction"]
    bfmt = parameter_schema(planner_spec("BFMT"))["properties"]["balanced"]
    assert bfmt["readOnly"] is True and bfmt["const"] is False


def test_validate_params_coerces() -> None:
    prm, rrt = planner_spec("PRM"), planner_spec("RRT")
    assert validate_params(prm, {"max_nearest_neighbors": "20"}) == {"max_nearest_neighbors": 20}
    assert validate_params(prm, {"max_nearest_neighbors": 1e3}) == {"max_nearest_neighbors": 1000}
    assert validate_params(rrt, {"range": "0.5", "goal_bias": 0}) == {
        "range": 0.5,
        "goal_bias": 0.0,
    }
    for text, value in [("true", True), ("False", False), ("1", True), ("0", False), (1, True)]:
        assert validate_params(rrt, {"intermediate_states": text}) == {"intermediate_states": value}
    given = {"intermediate_states": True, "range": 2, "goal_bias": 0.1}
    assert list(validate_params(rrt, given)) == ["range", "goal_bias", "intermediate_states"]
    assert validate_params(rrt, {}) == {}


@pytest.mark.parametrize(
    ("planner", "params", "message"),
    [
        (
            "PRM",
            {"foo": 1},
            r"PRM has no parameter 'foo': expected one of \['max_nearest_neighbors'\]",
        ),
        ("AORRTC", {"range": 1}, "AORRTC has no parameter 'range': it takes none"),
        ("RRT", {"range": -1}, "range must be >= 0, got -1"),
        ("RRT", {"range": "-1"}, "range must be >= 0, got -1"),
        ("RRT", {"goal_bias": 2}, "goal_bias must be <= 1, got 2"),
        ("RRT", {"range": "far"}, "range must be a number, got 'far'"),
        ("RRT", {"range": float("nan")}, "range must be finite"),
        ("RRT", {"range": True}, "range must be a number, got True"),
        ("RRT", {"intermediate_states": "yes"}, "intermediate_states must be a boolean"),
        ("RRT", {"intermediate_states": 2}, "intermediate_states must be a boolean"),
        ("PRM", {"max_nearest_neighbors": "12.5"}, "must be an integer, got '12.5'"),
        ("PRM", {"max_nearest_neighbors": 4}, "max_nearest_neighbors must be >= 8, got 4"),
        ("KPIECE1", {"min_valid_path_fraction": 0}, "min_valid_path_fraction must be > 0, got 0"),
        ("BFMT", {"balanced": True}, "BFMT's balanced cannot be changed from False"),
        ("BITstar", {"use_strict_queue_ordering": "0"}, "from True: No effect in OMPL 2.0"),
        ("RRTstar", {"pruned_measure": True}, "pruned_measure needs informed_sampling"),
        ("RRTstar", {"ordered_sampling": True}, "ordered_sampling needs informed_sampling"),
        (
            "RRTstar",
            {"informed_sampling": True, "sample_rejection": True},
            "exclude each other",
        ),
        ("BITstar", {"use_just_in_time_sampling": True}, "needs use_k_nearest off"),
    ],
)
def test_validate_params_errors(planner: str, params: dict[str, Any], message: str) -> None:
    with pytest.raises(CatalogError, match=message):
        validate_params(planner_spec(planner), params)
    with pytest.raises(CatalogError, match=message):
        create_planner(planner, None, params)  # fails before building anything


def test_fixed_parameters_accept_their_value_and_combinations_that_work() -> None:
    bfmt, rrtstar, bitstar = planner_spec("BFMT"), planner_spec("RRTstar"), planner_spec("BITstar")
    assert validate_params(bfmt, {"balanced": "0", "optimality": 1}) == {
        "balanced": False,
        "optimality": True,
    }
    assert validate_params(rrtstar, {"focus_search": True, "pruned_measure": True})
    assert validate_params(rrtstar, {"sample_rejection": True, "ordered_sampling": True})
    assert validate_params(bitstar, {"use_k_nearest": 0, "use_just_in_time_sampling": 1})


def test_enum_parameters() -> None:
    mode = ParamSpec(
        name="mode", type="enum", default="fast", choices=("fast", "safe"), description="how"
    )
    assert mode.coerce("SAFE") == "safe"
    with pytest.raises(CatalogError, match=r"mode must be one of \['fast', 'safe'\], got 'slow'"):
        mode.coerce("slow")
    schema = json_schema("demo", "a demo", [mode])
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["properties"]["mode"]["enum"] == ["fast", "safe"]
    assert schema["properties"]["mode"]["type"] == "string"


def test_reported_params_parses_print_settings(si: Any) -> None:
    class Printed:
        def printSettings(self) -> str:  # noqa: N802 (OMPL's name)
            return "Declared parameters for planner kBITstar:\nrewire_factor = 1.1\nx =  1e+06 \n"

    assert reported_params(Printed()) == {"rewire_factor": "1.1", "x": "1e+06"}
    bitstar = create_planner("BITstar", si, {"samples_per_batch": 1_000_000, "rewire_factor": 2.5})
    reported = reported_params(bitstar)
    assert reported["samples_per_batch"] == "1000000" and reported["rewire_factor"] == "2.5"
    assert reported_params(create_planner("PRMstar", si)) == {}


def test_a_planner_spec_is_plain_data() -> None:
    spec = planner_spec("KPIECE1")
    again = PlannerSpec.model_validate_json(spec.model_dump_json())
    assert again == spec
    with pytest.raises(CatalogError, match="KPIECE1 has no parameter 'k'"):
        spec.param("k")
