"""Hand-written sample files of the Vizmo-specific formats (formats.md 1.8): a debug replay,
regions, sketch paths, a camera view and a workspace skeleton.

:func:`write_samples` puts them in a folder for the shared fuzz test; the format tests read
the texts from :data:`SAMPLES` directly.
"""

from __future__ import annotations

import pathlib

from tests.sample_files import write_texts

DEBUG_VD = """\
AddNode    0 -4.5 -4.5 0
AddNode    0 4.5 -4.5 0.5
Query    0 -4.5 -4.5 0    0 4.5 -4.5 0.5
AddTempCfg    0 0 0 0.25 0
AddTempRay    0 1 0 0
AddTempEdge    0 -4.5 -4.5 0    0 0 0 0.25
Comment connecting #1 to #2
AddEdge    0 -4.5 -4.5 0    0 4.5 -4.5 0.5
ClearLastTemp
AddRegion 0 BOX2D -1 -1 1 1
AddNode    0 4.5 4.5 1
AddEdge    0 4.5 -4.5 0.5    0 4.5 4.5 1
QueryInstruction    0 -4.5 -4.5 0    0 4.5 4.5 1
RemoveEdge    0 -4.5 -4.5 0    0 4.5 -4.5 0.5
RemoveRegion 0 BOX2D -1 -1 1 1
ClearComments
RemoveNode    0 4.5 4.5 1
ClearAll
"""
"""A planar rotational robot's (x y theta) debug log: three nodes, edges, temporaries, a
region, a query and PMPL's ignored ``Query`` line."""

LEGACY_VD = """\
AddNode -4.5 -4.5 0.25
AddNode 4.5 4.5 0.75
AddEdge -4.5 -4.5 0.25 4.5 4.5 0.75
"""
"""Pre-2012 cfgs without a robot index (orientation in turns)."""

REGIONS = """\
#####RegionFile#####
2 BOX -1 -1 -1 1 1 1
0 BOX2D -5 -5 -3 -2.5
1 SPHERE 0 0 4 1.5
0 SPHERE2D 2 3 0 0.75
"""

PATHMAP = """\
#####PathsFile#####
NumPaths 2
Type Mouse
Validity 1
NumPoints 3
-4.5 -4.5 0
0 0 0
4.5 4.5 0
Type CameraPath
Validity 0
NumPoints 2
0 0 10
0 1 9.5
"""

USERPATH = """\
Workspace Path
1
3
-4.5 -4.5 0
0 0.5 0
4.5 4.5 0
"""

CAMERA = """\
Camera Configuration: Eye, At, Up
0 -20 15
0 0 0
0 0 1
"""

SKELETON_GRAPH = """\
4 3
10 0 0 0
11 5 0 0
12 5 5 0
13 0 5 1.5
10 11 2 1.5 0.25 0 3.5 -0.25 0
11 12 0
12 13 1 2.5 5 0.75
"""
"""A corridor skeleton: vertex ids not starting at 0, edges with 2, 0 and 1 intermediates."""

SAMPLES: dict[str, str] = {
    "debug.vd": DEBUG_VD,
    "legacy.vd": LEGACY_VD,
    "user.regions": REGIONS,
    "sketch.pathmap": PATHMAP,
    "sketch.userpath": USERPATH,
    "view.camera": CAMERA,
    "corridors.graph": SKELETON_GRAPH,
}


def write_samples(folder: pathlib.Path) -> list[pathlib.Path]:
    """One valid file of each Vizmo-specific format, written into ``folder``."""
    return write_texts(folder, SAMPLES)
