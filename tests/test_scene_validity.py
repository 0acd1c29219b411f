"""Path validity for the viewer: frames checked with every robot (those the path does not
move standing at rest), and the colliding bodies named by their rows in the scene document."""

from __future__ import annotations

import numpy as np
import pytest

from vizmo.collision import CollisionWorld
from vizmo.demo.scenes import arm, narrow
from vizmo.model import Environment, Path, Roadmap
from vizmo.scene import body_rows, path_validity, roadmap_validity, scene_document
from vizmo.scene.roadmap_index import RoadmapIndex


def two_cubes() -> Environment:
    """The narrow plates with a second cube robot: bodies robot/0, robot/1, then the plates."""
    environment = narrow().environment
    robot, *plates = environment.multibodies
    return environment.model_copy(update={"multibodies": [robot, robot, *plates]})


def test_body_rows_are_the_document_rows() -> None:
    for environment in (arm().environment, two_cubes()):
        rows = body_rows(environment)
        for index, body in enumerate(scene_document(environment).bodies):
            assert rows[body.name] == [index]
    assert body_rows(arm().environment)["robot/0"] == [0, 1, 2, 3], "a robot names all its bodies"


def test_robots_the_path_does_not_move_stand_at_rest() -> None:
    world = CollisionWorld(two_cubes())
    frames = np.array([[-3.0, 0, 0, 0, 0, 0], [3.0, 0, 0, 0, 0, 0]])
    path = Path(configs={0: frames})
    beside = path_validity(world, path, rest={1: [3.0, 0, 0, 0, 0, 0]})
    assert (beside.valid, beside.colliding, beside.invalid) == ([True, False], [[], [0, 1]], 1)
    at_origin = path_validity(world, path)
    assert at_origin.valid == [True, True], "by default the other cube stands at the origin"
    on_top = path_validity(world, Path(configs={0: frames[:1], 1: frames}))
    assert on_top.colliding == [[0, 1], []], "robot 0 holds its last frame"


def test_a_robot_leaving_the_boundary_collides_with_all_its_bodies() -> None:
    world = CollisionWorld(arm().environment)
    frames = np.zeros((2, 9))
    frames[:, 2] = 1.0
    frames[1, 0] = 4.9  # the base reaches past x = 5
    result = path_validity(world, Path(configs={0: frames}))
    assert result.valid == [True, False] and result.colliding == [[], [0, 1, 2, 3]]


def test_paths_without_configurations() -> None:
    world = CollisionWorld(narrow().environment)
    assert path_validity(world, Path()).model_dump() == {
        "frames": 0,
        "valid": [],
        "colliding": [],
        "invalid": 0,
    }
    with pytest.raises(ValueError, match="per-link poses"):
        path_validity(world, Path(link_poses=np.zeros((2, 1, 6))))
    with pytest.raises(ValueError, match=r"moves robots \[3\]"):
        path_validity(world, Path(configs={3: np.zeros((2, 6))}))


def test_an_edge_is_checked_through_its_intermediate_configurations() -> None:
    """Three edges between the same two valid nodes above the plates: straight, through a
    valid detour, and through a configuration in the upper plate. Only the last is invalid,
    and the node order of the listing does not matter."""
    above = [[-6.0, 2.5, 0, 0, 0, 0], [6.0, 2.5, 0, 0, 0, 0], [-6.0, 2.5, 6, 0, 0, 0]]
    roadmap = Roadmap.from_arrays(
        np.arange(3),
        np.array(above),
        np.array([[0, 1], [2, 0], [1, 2]]),
        intermediate_offsets=np.array([0, 0, 1, 2]),
        intermediates=np.array([[-6.0, 2.5, 3, 0, 0, 0], [0.0, 0.75, 0, 0, 0, 0]]),
    )
    world = CollisionWorld(narrow().environment)
    nodes, edges = roadmap_validity(world, roadmap)
    assert nodes.tolist() == [True, True, True]
    # pairs in buffer order: (0 1) straight, (0 2) through a free point, (1 2) through a plate
    assert RoadmapIndex.of(roadmap).pairs.tolist() == [[0, 1], [0, 2], [1, 2]]
    assert edges.tolist() == [True, True, False]
    straight = Roadmap.from_arrays(np.arange(3), np.array(above), roadmap.edges)
    assert roadmap_validity(world, straight)[1].tolist() == [True, True, True]
