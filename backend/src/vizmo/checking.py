"""``vizmo check``: the validity of every configuration and roadmap edge of a problem."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vizmo.collision import CollisionWorld, check_batch, check_edges
from vizmo.errors import FormatError
from vizmo.formats import query
from vizmo.formats.cfg import CfgLineReader, CfgUnits, detect_indexed, group_by_robot, token_lines
from vizmo.formats.registry import read_environment, read_path, read_roadmap
from vizmo.model import Environment, QuerySet, Roadmap, RobotSequences
from vizmo.scene.positions import check_path_robots, obstacle_frames, robot_frames


@dataclass
class _Configurations:
    """Configurations from one source, frame by frame: robot index -> (N, D), and moving
    obstacle index -> (N, D) for a path that moves obstacles too."""

    source: str
    configs: RobotSequences
    ids: list[int] | None = None
    obstacles: RobotSequences = field(default_factory=dict)

    @property
    def size(self) -> int:
        return min((len(c) for c in self.configs.values()), default=0)


def _waypoints(found: QuerySet) -> RobotSequences:
    """Every waypoint of every query, concatenated per robot."""
    merged: dict[int, list[np.ndarray]] = {}
    for item in found.queries:
        for robot, configs in item.waypoints.items():
            merged.setdefault(robot, []).append(configs)
    return {robot: np.concatenate(parts) for robot, parts in merged.items()}


def _collected(
    environment: Environment,
    query_file: str | None,
    path_file: str | None,
    roadmap: Roadmap | None,
    cfgs: list[str],
) -> list[_Configurations]:
    sources = []
    if query_file is not None:
        found = query.read(query_file, environment=environment)
        sources.append(_Configurations("query", _waypoints(found)))
    if path_file is not None:
        path = read_path(path_file, environment=environment)
        try:
            check_path_robots(environment, path)
        except ValueError as error:
            message = f"the path does not fit the environment: {error}"
            raise FormatError(message, file=path_file) from None
        robots = {r: robot_frames(environment, path, r) for r in path.configs}
        sources.append(_Configurations("path", robots, obstacles=obstacle_frames(path)))
    if roadmap is not None:
        sources.append(
            _Configurations("map", {roadmap.robot: roadmap.configs}, roadmap.ids.tolist())
        )
    if cfgs:
        sources.append(_Configurations("cfg", _cfg_arguments(environment, cfgs)))
    return sources


def _cfg_arguments(environment: Environment, texts: list[str]) -> RobotSequences:
    """``--cfg`` values, one configuration each, read like the lines of a query file."""
    units = CfgUnits(environment)
    tokens = token_lines("\n".join(texts))
    reader = CfgLineReader(units, detect_indexed(tokens, units), file="--cfg")
    return group_by_robot([reader.parse(line) for line in tokens], units, reader.indexed)


def _configuration_reports(
    world: CollisionWorld, sources: list[_Configurations]
) -> list[dict[str, Any]]:
    reports: list[dict[str, Any]] = []
    for source in sources:
        if source.size == 0:
            continue
        configs = {robot: c[: source.size] for robot, c in source.configs.items()}
        obstacles = {k: c[: source.size] for k, c in source.obstacles.items()}
        result = check_batch(world, configs, obstacles)
        assert result.collisions is not None
        for row in range(source.size):
            report: dict[str, Any] = {
                "index": len(reports),
                "source": source.source,
                "source_index": row,
                "valid": bool(result.valid[row]),
                "collisions": [list(pair) for pair in result.collisions[row]],
            }
            if source.ids is not None:
                report["id"] = source.ids[row]
            reports.append(report)
    return reports


def _edge_reports(world: CollisionWorld, roadmap: Roadmap) -> list[dict[str, Any]]:
    pairs = roadmap.undirected_edges()
    if len(pairs) == 0:
        return []
    starts = {roadmap.robot: roadmap.configs[pairs[:, 0]]}
    goals = {roadmap.robot: roadmap.configs[pairs[:, 1]]}
    result = check_edges(world, starts, goals)
    ids = roadmap.ids
    return [
        {"from": int(ids[a]), "to": int(ids[b]), "valid": bool(valid)}
        for (a, b), valid in zip(pairs.tolist(), result.valid.tolist(), strict=True)
    ]


def check_files(
    env_file: str,
    *,
    query_file: str | None = None,
    path_file: str | None = None,
    map_file: str | None = None,
    cfgs: list[str] | None = None,
) -> dict[str, Any]:
    """The report of ``vizmo check``: configurations, roadmap edges and the counts."""
    environment = read_environment(env_file)
    roadmap = read_roadmap(map_file, environment=environment) if map_file else None
    world = CollisionWorld(environment)
    sources = _collected(environment, query_file, path_file, roadmap, cfgs or [])
    configurations = _configuration_reports(world, sources)
    edges = _edge_reports(world, roadmap) if roadmap is not None else []
    items = [*configurations, *edges]
    valid = sum(1 for item in items if item["valid"])
    return {
        "configurations": configurations,
        "edges": edges,
        "valid": valid,
        "invalid": len(items) - valid,
    }
