"""Hypothesis strategies for the Vizmo-specific models (regions, replays, sketches, ...)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from vizmo.model import (
    CameraView,
    Region,
    RegionShape,
    RegionType,
    Replay,
    ReplayCommand,
    ReplayOp,
    Skeleton,
    Sketch,
    SketchInput,
    SketchSet,
)
from vizmo.model.regions import REGION_VALUE_COUNTS
from vizmo.model.replay import CFG_COUNTS

VALUES = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
COMMENT_TEXT = st.text(
    st.characters(codec="utf-8", exclude_categories=("Cc", "Cs", "Zl", "Zp")), max_size=20
).map(str.strip)


@st.composite
def regions(draw: st.DrawFn) -> Region:
    shape = draw(st.sampled_from(list(RegionShape)))
    count = REGION_VALUE_COUNTS[shape]
    if shape in (RegionShape.BOX, RegionShape.BOX2D):
        corners = [
            sorted(draw(st.lists(VALUES, min_size=2, max_size=2))) for _ in range(count // 2)
        ]
        values = tuple([c[0] for c in corners] + [c[1] for c in corners])
    else:
        values = (*draw(st.lists(VALUES, min_size=3, max_size=3)), draw(st.floats(0, 1e3)))
    return Region(type=draw(st.sampled_from(list(RegionType))), shape=shape, values=values)


@st.composite
def replays(draw: st.DrawFn, width: int | None = None, robots: int = 2) -> Replay:
    """Commands over a small pool of cfgs (so edges and removals meet known nodes)."""
    dofs = width or draw(st.integers(1, 4))
    pool = np.array(
        draw(st.lists(st.lists(VALUES, min_size=dofs, max_size=dofs), min_size=1, max_size=4))
    )
    commands = []
    for op in draw(st.lists(st.sampled_from(list(ReplayOp)), max_size=12)):
        count = CFG_COUNTS.get(op, 0)
        rows = draw(st.lists(st.integers(0, len(pool) - 1), min_size=count, max_size=count))
        commands.append(
            ReplayCommand(
                op=op,
                robot=draw(st.integers(0, robots - 1)) if count else 0,
                cfgs=pool[rows] if count else np.zeros((0, 0)),
                valid=draw(st.booleans()) if op is ReplayOp.ADD_TEMP_CFG else True,
                text=draw(COMMENT_TEXT) if op is ReplayOp.COMMENT else "",
                region=draw(regions())
                if op in (ReplayOp.ADD_REGION, ReplayOp.REMOVE_REGION)
                else None,
            )
        )
    return Replay(commands=commands)


def point_arrays(max_size: int = 5) -> st.SearchStrategy[np.ndarray]:
    return st.lists(st.lists(VALUES, min_size=3, max_size=3), max_size=max_size).map(
        lambda rows: np.array(rows, dtype=np.float64).reshape(-1, 3)
    )


@st.composite
def sketch_sets(draw: st.DrawFn) -> SketchSet:
    paths = [
        Sketch(
            input=draw(st.sampled_from(list(SketchInput))), valid=draw(st.booleans()), points=points
        )
        for points in draw(st.lists(point_arrays(), max_size=3))
    ]
    return SketchSet(paths=paths)


@st.composite
def cameras(draw: st.DrawFn) -> CameraView:
    vector = st.tuples(VALUES, VALUES, VALUES)
    eye = draw(vector)
    at = draw(vector.filter(lambda v: v != eye))
    up = draw(vector.filter(any))
    return CameraView(eye=eye, at=at, up=up)


@st.composite
def skeletons(draw: st.DrawFn) -> Skeleton:
    ids = np.array(
        draw(st.lists(st.integers(-(10**18) + 1, 10**18 - 1), unique=True, max_size=6)),
        dtype=np.int64,
    )
    points = (
        draw(point_arrays(0))
        if not len(ids)
        else np.array(
            draw(
                st.lists(
                    st.lists(VALUES, min_size=3, max_size=3), min_size=len(ids), max_size=len(ids)
                )
            )
        )
    )
    edge_rows = st.tuples(st.integers(0, len(ids) - 1), st.integers(0, len(ids) - 1))
    edges = draw(st.lists(edge_rows, max_size=6)) if len(ids) else []
    polylines = [draw(point_arrays(3)) for _ in edges]
    return Skeleton.from_polylines(
        ids, points.reshape(-1, 3), np.array(edges, dtype=np.int64), polylines
    )
