"""The demo workspaces: each demo problem's files, with a PRM roadmap and path planned for it
(or, for a demo that comes with its own path, that path).

A workspace is flat: the ``.env``, its BYU ``.g`` meshes, the ``.query`` and, where PRM
solves the query in a couple of seconds, the ``.map`` and ``.path`` of a seeded run. The
*crossing* demo's path is hand-made: the robot goes straight down the corridor while the
door (a moving obstacle) slides across it, and the two meet in a few frames.

The *narrow* query starts in the slot between the plates, which uniform sampling practically
never reaches (the cube fits only with its tilt and height nearly exact), so PRM alone does
not get out of it. Its workspace query therefore goes through a waypoint at the slot's mouth:
the cube slides straight out of the slot, then PRM takes it to the goal. The scene and the
``vizmo demo`` files stay as :mod:`vizmo.demo.scenes` makes them.

After solving, each roadmap grows to a set number of milestones, so there is more of it to
look at. The files repeat from run to run: PRM's milestones are the seeded sampler's valid
samples in order, whenever they are added, as long as the solve ends within PRM's first
growing phase (0.4 s); after it, PRM also expands its roadmap for as long as time allows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vizmo.demo.scenes import Demo, arm, crossing, maze, narrow
from vizmo.formats import byu, env, path, query, roadmap
from vizmo.model import Query, QuerySet
from vizmo.planning.request import PlanRequest
from vizmo.planning.run import plan_request

SEED = 2
"""The seed of every demo's PRM run (one that solves the maze in about 0.2 s)."""
TIME_LIMIT = 3.0
"""Seconds each demo's run may take at most."""
NARROW_MOUTH_X = 6.0
"""Where the narrow cube stops sliding out of the slot (the plates end at x = 5, and the
cube reaches 0.4 from its centre)."""


@dataclass(frozen=True)
class DemoWorkspace:
    name: str
    description: str
    files: dict[str, bytes]
    """Workspace-relative POSIX path -> contents."""
    opens: dict[str, str]
    """What the viewer opens by default: ``env``, ``query``, and ``map`` and ``path`` when
    the workspace has them -> the file."""


@dataclass(frozen=True)
class _Spec:
    demo: Demo
    description: str
    milestones: int = 0
    """The roadmap size PRM grows to after solving (0: what the first solution needs; a
    demo that comes with its path is not planned)."""


def _through_mouth(demo: Demo) -> Demo:
    """The narrow demo with its query passing the slot's mouth (see the module docstring)."""
    start, goal = demo.queries.queries[0].waypoints[0]
    mouth = start.copy()
    mouth[0] = NARROW_MOUTH_X
    queries = QuerySet(queries=[Query(waypoints={0: np.array([start, mouth, goal])})])
    return Demo(demo.name, demo.environment, queries)


def _specs() -> list[_Spec]:
    return [
        _Spec(
            _through_mouth(narrow()),
            "A cube between two parallel plates (thesis Fig. 9): it slides out of the slot, "
            "where it barely fits, and PRM takes it to its goal.",
            milestones=200,
        ),
        _Spec(
            arm(),
            "A three-link revolute arm on a free base next to a table: a PRM roadmap over its "
            "nine degrees of freedom.",
            milestones=120,
        ),
        _Spec(
            maze(),
            "A square robot in a 2D maze of unit wall blocks: PRM's roadmap fills the "
            "corridors and joins start and goal through them.",
            milestones=150,
        ),
        _Spec(
            crossing(),
            "A square robot crossing a corridor while a door (a moving obstacle with its own "
            "path) slides across it: play the path and the frames where they meet turn red.",
        ),
    ]


def _planned(spec: _Spec, env_name: str) -> dict[str, bytes]:
    """The ``.map`` and ``.path`` of the seeded PRM run on the demo's query, if it solves it."""
    demo = spec.demo
    environment = demo.environment
    request = PlanRequest(planner="PRM", time_limit=TIME_LIMIT, seed=SEED)
    result = plan_request(environment, demo.queries, request, milestones=spec.milestones)
    if not result.exact or result.path is None:
        return {}
    graph = result.roadmap.model_copy(update={"env_file": env_name})
    return {
        f"{demo.name}.map": roadmap.dumps(graph, environment).encode(),
        f"{demo.name}.path": path.dumps(result.path, environment).encode(),
    }


def _workspace(spec: _Spec) -> DemoWorkspace:
    demo = spec.demo
    environment = demo.environment
    files = {name: byu.dumps(mesh).encode() for name, mesh in environment.meshes.items()}
    env_name, query_name = f"{demo.name}.env", f"{demo.name}.query"
    files[env_name] = env.dumps(environment).encode()
    files[query_name] = query.dumps(demo.queries, environment).encode()
    opens = {"env": env_name, "query": query_name}
    if demo.path is not None:
        outputs = {f"{demo.name}.path": path.dumps(demo.path, environment).encode()}
    else:
        outputs = _planned(spec, env_name)
    files |= outputs
    opens |= {name.rsplit(".", 1)[1]: name for name in outputs}
    return DemoWorkspace(demo.name, spec.description, files, opens)


def demo_workspaces() -> list[DemoWorkspace]:
    """The narrow, arm, maze and crossing workspaces, planned anew (a few seconds in all)."""
    return [_workspace(spec) for spec in _specs()]
