"""Edits of paths (frames put, inserted and removed, for every robot the path moves at
once; a moving obstacle's own frames put or taken away) and of query sets (queries put,
inserted and removed)."""

from __future__ import annotations

import numpy as np

from vizmo.editing.configs import configuration_rows
from vizmo.editing.edits import (
    Edit,
    PutFrames,
    PutMotion,
    PutQuery,
    RemoveFrames,
    RemoveQuery,
    Rows,
)
from vizmo.editing.errors import EditError
from vizmo.model.sequences import Path, Query, QuerySet


def _robot_frames(path: Path) -> int:
    """How many frames the robots' configurations run to (a frame edit's range; the
    obstacles' own frames may run longer), or an EditError for a path without any."""
    if path.link_poses is not None:
        raise EditError("this path holds per-link poses, which cannot be edited frame by frame")
    if not path.configs:
        raise EditError("this path moves no robot")
    return max(len(c) for c in path.configs.values())


def _put_frames(path: Path, edit: PutFrames) -> tuple[Path, Edit, Edit]:
    frames = _robot_frames(path)
    robots = sorted(path.configs)
    if sorted(edit.configs) != robots:
        raise EditError(f"give frames for every robot the path moves: {robots}")
    new = {
        r: configuration_rows(edit.configs[r], path.configs[r].shape[1], f"robot {r}")
        for r in robots
    }
    counts = {len(rows) for rows in new.values()}
    if len(counts) != 1 or 0 in counts:
        raise EditError("give the same number of frames (at least one) for every robot")
    count = counts.pop()
    end = edit.index if edit.insert else edit.index + count
    if edit.index > frames or end > frames:
        raise EditError(f"the path has {frames} frames")
    if edit.insert:
        configs = {r: np.insert(path.configs[r], edit.index, new[r], axis=0) for r in robots}
        undo: Edit = RemoveFrames(index=edit.index, count=count)
    else:
        configs = {r: path.configs[r].copy() for r in robots}
        for r in robots:
            configs[r][edit.index : end] = new[r]
        undo = PutFrames(
            index=edit.index,
            configs={r: path.configs[r][edit.index : end].tolist() for r in robots},
            node_ids=_node_ids(path, edit.index, end),
        )
    node_ids = None
    if path.node_ids is not None:
        given = edit.node_ids or {}
        node_ids = {}
        for r, ids in path.node_ids.items():
            put = np.asarray(given.get(r, [-1] * count), np.int64)
            if len(put) != count:
                raise EditError(f"robot {r}: {len(put)} node ids for {count} frames")
            if edit.insert:
                node_ids[r] = np.insert(ids, edit.index, put)
            else:
                node_ids[r] = ids.copy()
                node_ids[r][edit.index : end] = put
    return path.model_copy(update={"configs": configs, "node_ids": node_ids}), edit, undo


def _node_ids(path: Path, start: int, end: int) -> dict[int, list[int]] | None:
    if path.node_ids is None:
        return None
    return {r: ids[start:end].tolist() for r, ids in path.node_ids.items()}


def _remove_frames(path: Path, edit: RemoveFrames) -> tuple[Path, Edit, Edit]:
    frames = _robot_frames(path)
    end = edit.index + edit.count
    if end > frames:
        raise EditError(f"the path has {frames} frames")
    undo = PutFrames(
        index=edit.index,
        configs={r: c[edit.index : end].tolist() for r, c in path.configs.items()},
        insert=True,
        node_ids=_node_ids(path, edit.index, end),
    )
    keep = np.ones(frames, bool)
    keep[edit.index : end] = False
    configs = {r: c[keep[: len(c)]] for r, c in path.configs.items()}
    node_ids = None
    if path.node_ids is not None:
        node_ids = {r: i[keep[: len(i)]] for r, i in path.node_ids.items()}
    return path.model_copy(update={"configs": configs, "node_ids": node_ids}), edit, undo


def _put_motion(path: Path, edit: PutMotion) -> tuple[Path, Edit, Edit]:
    """Whether the frames fit the obstacle (moving, its DOF count) is the environment's to
    say: the caller checks the edited path against it."""
    old = path.obstacles.get(edit.obstacle)
    undo = PutMotion(obstacle=edit.obstacle, configs=[] if old is None else old.tolist())
    obstacles = dict(path.obstacles)
    if edit.configs:
        width = len(edit.configs[0])
        if width == 0:
            raise EditError(f"obstacle {edit.obstacle}: a configuration needs its DOF values")
        obstacles[edit.obstacle] = configuration_rows(
            edit.configs, width, f"obstacle {edit.obstacle}"
        )
    else:
        obstacles.pop(edit.obstacle, None)
    return path.model_copy(update={"obstacles": obstacles}), edit, undo


def apply_path_edit(path: Path, edit: Edit) -> tuple[Path, Edit, Edit]:
    if isinstance(edit, PutFrames):
        return _put_frames(path, edit)
    if isinstance(edit, RemoveFrames):
        return _remove_frames(path, edit)
    if isinstance(edit, PutMotion):
        return _put_motion(path, edit)
    raise EditError(f"a path cannot take the edit {edit.op!r}")


def _query(waypoints: dict[int, Rows]) -> Query:
    if not waypoints or any(len(rows) < 2 for rows in waypoints.values()):
        raise EditError("a query needs a start and a goal: 2 or more waypoints per robot")
    try:
        return Query(waypoints={r: np.asarray(rows, np.float64) for r, rows in waypoints.items()})
    except ValueError as error:
        raise EditError(f"not a query: {error}") from None


def apply_query_edit(queries: QuerySet, edit: Edit) -> tuple[QuerySet, Edit, Edit]:
    items = list(queries.queries)
    if isinstance(edit, PutQuery):
        limit = len(items) if edit.insert else len(items) - 1
        if edit.index > limit:
            raise EditError(f"there are {len(items)} queries")
        query = _query(edit.waypoints)
        undo: Edit
        if edit.insert:
            items.insert(edit.index, query)
            undo = RemoveQuery(index=edit.index)
        else:
            old = items[edit.index]
            items[edit.index] = query
            undo = PutQuery(
                index=edit.index, waypoints={r: w.tolist() for r, w in old.waypoints.items()}
            )
        return queries.model_copy(update={"queries": items}), edit, undo
    if isinstance(edit, RemoveQuery):
        if edit.index >= len(items):
            raise EditError(f"there are {len(items)} queries")
        old = items.pop(edit.index)
        undo = PutQuery(
            index=edit.index,
            waypoints={r: w.tolist() for r, w in old.waypoints.items()},
            insert=True,
        )
        return queries.model_copy(update={"queries": items}), edit, undo
    raise EditError(f"a query file cannot take the edit {edit.op!r}")
