"""A small roadmap of the narrow scene whose node and edge answers are worked out by hand
(the tests of picked roadmap items use it)."""

from __future__ import annotations

import numpy as np

from vizmo.demo.scenes import narrow
from vizmo.formats import roadmap as roadmap_format
from vizmo.model import Roadmap

NODES = np.array(
    [
        [-6.0, 2.5, -6, 0, 0, 0],
        [-3.0, 2.5, -6, 0, 0, 0],
        [0.0, 2.5, -6, 0, 0, 0],
        [3.0, 2.5, -6, 0, 0, 0],
        [6.0, 2.5, 6, 0, 0, 0],  # alone: the second component
    ]
)
IDS = np.array([10, 20, 30, 40, 50])
EDGES = np.array([[0, 1], [1, 0], [1, 2], [2, 2], [2, 3], [3, 1], [3, 2]])
"""(0 1) both ways with different weights, (2 2) a self-loop, (1 3) only from the higher row
with two intermediates, (2 3) both ways with different intermediates."""
WEIGHTS = np.array([1.0, 9.0, 2.0, 0.5, 3.0, 4.0, 3.5])
INTERMEDIATES = np.array(
    [
        [1.0, 2.0, -6, 0, 0, 0],  # 2 -> 3
        [1.5, 3.0, -6, 0, 0, 0.5],  # 3 -> 1, first
        [-1.5, 3.0, -6, 0, 0, -0.5],  # 3 -> 1, second
        [2.0, 2.0, -6, 0, 0, 0],  # 3 -> 2
    ]
)
OFFSETS = np.array([0, 0, 0, 0, 0, 1, 3, 4])
PAIRS = [[0, 1], [1, 2], [1, 3], [2, 2], [2, 3]]


def hand_roadmap() -> Roadmap:
    """Written by the writer in this edge order (it groups edges by source row)."""
    return Roadmap.from_arrays(
        IDS,
        NODES,
        EDGES,
        WEIGHTS,
        intermediate_offsets=OFFSETS,
        intermediates=INTERMEDIATES,
        env_file="narrow.env",
    )


def hand_map_file() -> bytes:
    """The roadmap as a ``.map`` naming ``narrow.env``."""
    return roadmap_format.dumps(hand_roadmap(), narrow().environment).encode()
