"""Planner debug replays (``.vd``): the commands a planner logged while it built a roadmap,
and :class:`ReplayState`, the scene after some of them, for scrubbing through a replay.

Nodes are known by their configuration: an edge, a removal or a query names its nodes by
exact cfg match (and robot). A command that names an unknown node, removes what is not
there or adds a node twice does not stop the replay: it is skipped and recorded as a
:class:`ReplayProblem`, so a viewer can show the rest of a planner's log (the file itself
is well-formed; it is the planner's bookkeeping that went wrong).
"""

from __future__ import annotations

import dataclasses
from collections import deque
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from pydantic import Field, model_validator

from vizmo.model.arrays import DomainModel, Floats
from vizmo.model.regions import Region
from vizmo.model.roadmap import Roadmap


class ReplayOp(StrEnum):
    """A debug command (the file's first word)."""

    ADD_NODE = "AddNode"
    REMOVE_NODE = "RemoveNode"
    ADD_EDGE = "AddEdge"
    REMOVE_EDGE = "RemoveEdge"
    ADD_TEMP_CFG = "AddTempCfg"
    ADD_TEMP_RAY = "AddTempRay"
    ADD_TEMP_EDGE = "AddTempEdge"
    CLEAR_ALL = "ClearAll"
    CLEAR_LAST_TEMP = "ClearLastTemp"
    CLEAR_COMMENTS = "ClearComments"
    COMMENT = "Comment"
    ADD_REGION = "AddRegion"
    REMOVE_REGION = "RemoveRegion"
    QUERY = "QueryInstruction"


CFG_COUNTS: dict[ReplayOp, int] = {
    ReplayOp.ADD_NODE: 1,
    ReplayOp.REMOVE_NODE: 1,
    ReplayOp.ADD_EDGE: 2,
    ReplayOp.REMOVE_EDGE: 2,
    ReplayOp.ADD_TEMP_CFG: 1,
    ReplayOp.ADD_TEMP_RAY: 1,
    ReplayOp.ADD_TEMP_EDGE: 2,
    ReplayOp.QUERY: 2,
}
"""How many configurations each command carries (none where not listed)."""

REGION_OPS = frozenset({ReplayOp.ADD_REGION, ReplayOp.REMOVE_REGION})


def comment_problem(text: str) -> str | None:
    """Why ``text`` cannot be a one-line comment that reads back the same, or None."""
    if text != text.strip() or len(text.splitlines()) > 1:
        return "a comment is one line without surrounding whitespace"
    return None


class ReplayCommand(DomainModel):
    """One command: ``cfgs`` (k, D) its configurations, all of robot ``robot`` (radians, in
    the robot's DOF layout); ``valid`` for AddTempCfg, ``text`` for Comment and ``region``
    for AddRegion and RemoveRegion."""

    op: ReplayOp
    robot: int = 0
    cfgs: Floats = Field(default_factory=lambda: np.zeros((0, 0)))
    valid: bool = True
    text: str = ""
    region: Region | None = None

    @model_validator(mode="after")
    def _check(self) -> ReplayCommand:
        count = CFG_COUNTS.get(self.op, 0)
        if self.cfgs.ndim != 2 or len(self.cfgs) != count or (count and not self.cfgs.shape[1]):
            raise ValueError(f"{self.op.value} carries {count} configurations as a (k, D) array")
        if not np.isfinite(self.cfgs).all():
            raise ValueError("configurations must be finite")
        if (self.region is not None) != (self.op in REGION_OPS):
            raise ValueError("AddRegion and RemoveRegion, and only they, carry a region")
        problem = comment_problem(self.text)
        if problem is not None or (self.text and self.op is not ReplayOp.COMMENT):
            raise ValueError(problem or "only a Comment carries text")
        if self.robot < 0:
            raise ValueError("robot indices are non-negative")
        return self


class Replay(DomainModel):
    """The commands of a ``.vd`` file in order; ``indexed`` whether its cfgs carried robot
    indices (pre-2012 PMPL wrote none)."""

    compare_exclude = frozenset({"indexed"})

    commands: list[ReplayCommand] = Field(default_factory=list)
    indexed: bool = True

    def count(self, op: ReplayOp) -> int:
        return sum(c.op is op for c in self.commands)


CfgKey = tuple[int, tuple[float, ...]]
"""A node's identity: its robot and exact configuration values."""


def cfg_key(robot: int, cfg: np.ndarray) -> CfgKey:
    return robot, tuple(float(v) for v in cfg)


def _pair(a: CfgKey, b: CfgKey) -> tuple[CfgKey, CfgKey]:
    """Edges are undirected (Vizmo adds and removes both directions): one order for both."""
    return (a, b) if a <= b else (b, a)


@dataclass(frozen=True, slots=True)
class ReplayProblem:
    step: int
    """Index of the command that could not be applied."""
    message: str


@dataclass(slots=True)
class ReplayState:
    """The scene after ``steps`` commands, as Vizmo's debug view draws it.

    ``nodes`` and ``edges`` are the roadmap so far (in the order added); the temporaries
    (cfgs with their validity, edges, the ray drawn from the last temporary cfg), the query
    and its path, and the comments are what ClearAll clears; ClearLastTemp drops the ray,
    the last temporary cfg and the last temporary edge. Regions stay until removed.
    """

    nodes: dict[CfgKey, None] = field(default_factory=dict)
    edges: dict[tuple[CfgKey, CfgKey], None] = field(default_factory=dict)
    temp_cfgs: list[tuple[CfgKey, bool]] = field(default_factory=list)
    temp_edges: list[tuple[CfgKey, CfgKey]] = field(default_factory=list)
    ray: CfgKey | None = None
    comments: list[str] = field(default_factory=list)
    regions: list[Region] = field(default_factory=list)
    query: tuple[CfgKey, CfgKey] | None = None
    query_path: list[CfgKey] = field(default_factory=list)
    """The query's nodes from source to target by fewest edges (empty when unconnected)."""
    problems: list[ReplayProblem] = field(default_factory=list)
    steps: int = 0

    def copy(self) -> ReplayState:
        """An independent snapshot (cfg keys and region objects are shared)."""
        return dataclasses.replace(
            self,
            nodes=dict(self.nodes),
            edges=dict(self.edges),
            temp_cfgs=list(self.temp_cfgs),
            temp_edges=list(self.temp_edges),
            comments=list(self.comments),
            regions=list(self.regions),
            query_path=list(self.query_path),
            problems=list(self.problems),
        )

    def step(self, command: ReplayCommand) -> None:
        """Apply one command (recording a problem instead where it cannot be applied)."""
        keys = [cfg_key(command.robot, c) for c in command.cfgs]
        problem = self._apply(command, keys)
        if problem is not None:
            self.problems.append(ReplayProblem(self.steps, problem))
        self.steps += 1

    def _apply(self, command: ReplayCommand, keys: list[CfgKey]) -> str | None:
        op = command.op
        if op is ReplayOp.ADD_NODE:
            if keys[0] in self.nodes:
                return "the node is already in the roadmap"
            self.nodes[keys[0]] = None
        elif op is ReplayOp.REMOVE_NODE:
            if keys[0] not in self.nodes:
                return "no such node to remove"
            del self.nodes[keys[0]]
            self.edges = {e: None for e in self.edges if keys[0] not in e}
        elif op in (ReplayOp.ADD_EDGE, ReplayOp.REMOVE_EDGE, ReplayOp.QUERY):
            missing = [k for k in keys if k not in self.nodes]
            if missing:
                return f"{op.value} names a configuration that is no node"
            pair = _pair(keys[0], keys[1])
            if op is ReplayOp.QUERY:
                self.query = (keys[0], keys[1])
                self.query_path = self._shortest_path(keys[0], keys[1])
            elif op is ReplayOp.ADD_EDGE:
                self.edges[pair] = None
            elif pair in self.edges:
                del self.edges[pair]
            else:
                return "no such edge to remove"
        elif op is ReplayOp.ADD_TEMP_CFG:
            self.temp_cfgs.append((keys[0], command.valid))
        elif op is ReplayOp.ADD_TEMP_RAY:
            self.ray = keys[0]
        elif op is ReplayOp.ADD_TEMP_EDGE:
            self.temp_edges.append((keys[0], keys[1]))
        elif op is ReplayOp.CLEAR_LAST_TEMP:
            self.ray = None
            del self.temp_cfgs[-1:], self.temp_edges[-1:]
        elif op is ReplayOp.CLEAR_ALL:
            self.ray, self.query = None, None
            self.temp_cfgs, self.temp_edges, self.comments, self.query_path = [], [], [], []
        elif op is ReplayOp.CLEAR_COMMENTS:
            self.comments = []
        elif op is ReplayOp.COMMENT:
            self.comments.append(command.text)
        elif op is ReplayOp.ADD_REGION:
            assert command.region is not None
            self.regions.append(command.region)
        else:
            if command.region not in self.regions:
                return "no such region to remove"
            self.regions.remove(command.region)
        return None

    def _shortest_path(self, source: CfgKey, target: CfgKey) -> list[CfgKey]:
        neighbours: dict[CfgKey, list[CfgKey]] = {}
        for a, b in self.edges:
            neighbours.setdefault(a, []).append(b)
            neighbours.setdefault(b, []).append(a)
        previous: dict[CfgKey, CfgKey | None] = {source: None}
        queue = deque([source])
        while queue and target not in previous:
            node = queue.popleft()
            for other in neighbours.get(node, []):
                if other not in previous:
                    previous[other] = node
                    queue.append(other)
        if target not in previous:
            return []
        path: list[CfgKey] = []
        at: CfgKey | None = target
        while at is not None:
            path.append(at)
            at = previous[at]
        return path[::-1]

    def roadmap(self, robot: int = 0) -> Roadmap:
        """The nodes and edges of one robot so far, as a roadmap (ids in order added, each
        edge listed both ways as in a PRM map)."""
        keys = [k for k in self.nodes if k[0] == robot]
        rows = {k: i for i, k in enumerate(keys)}
        width = len(keys[0][1]) if keys else 0
        pairs = [(rows[a], rows[b]) for a, b in self.edges if a in rows and b in rows]
        edges = np.array(pairs + [(b, a) for a, b in pairs], dtype=np.int64).reshape(-1, 2)
        configs = np.array([k[1] for k in keys], dtype=np.float64).reshape(len(keys), width)
        return Roadmap.from_arrays(np.arange(len(keys)), configs, edges, robot=robot)


def replay_state(commands: Replay, steps: int | None = None) -> ReplayState:
    """The state after the first ``steps`` commands (all of them by default)."""
    state = ReplayState()
    for command in commands.commands[:steps]:
        state.step(command)
    return state


def replay_checkpoints(commands: Replay, every: int) -> list[ReplayState]:
    """States after 0, every, 2 every, ... commands (and after the last), so that a viewer
    scrubbing backwards replays from the nearest checkpoint instead of from the start."""
    if every < 1:
        raise ValueError("every must be at least 1")
    state = ReplayState()
    states = [state.copy()]
    for command in commands.commands:
        state.step(command)
        if state.steps % every == 0 or state.steps == len(commands.commands):
            states.append(state.copy())
    return states
