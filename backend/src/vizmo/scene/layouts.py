"""The binary buffers the web client reads, described as data.

Every buffer is little-endian: a 4-byte ASCII magic, a uint32 version, one uint32 per count,
then each section as one contiguous C-order array. The header is a multiple of 4 bytes and the
sections of 4-byte elements (float32, uint32) come before those of 1-byte ones (uint8), which
a layout enforces, so every section starts at a multiple of its element size and the client
views it as a ``Float32Array``/``Uint32Array``/``Uint8Array`` without copying. A section's
shape names counts (``"N"``) or gives literal sizes (``"3"``).
"""

from __future__ import annotations

from itertools import pairwise
from typing import Literal, Self

from pydantic import BaseModel, ConfigDict, Field, model_validator

VERSION = 1
Dtype = Literal["float32", "uint32", "uint8"]
ITEMSIZE: dict[Dtype, int] = {"float32": 4, "uint32": 4, "uint8": 1}
"""Bytes per element of each dtype."""


class BufferSection(BaseModel):
    """One typed array of a buffer."""

    model_config = ConfigDict(frozen=True)

    name: str = Field(description="What the array holds.")
    dtype: Dtype = Field(description="Element type (little-endian).")
    shape: list[str] = Field(
        description="Dimensions, C order: names of the buffer's counts or literal sizes."
    )


class BufferLayout(BaseModel):
    """The header and sections of one kind of buffer."""

    model_config = ConfigDict(frozen=True)

    kind: str = Field(description="The buffer kind (the key in BUFFER_LAYOUTS).")
    magic: str = Field(description="The 4 ASCII characters the buffer starts with.")
    version: int = Field(description="The uint32 after the magic.")
    counts: list[str] = Field(description="Names of the uint32 counts after the version.")
    sections: list[BufferSection] = Field(description="The arrays after the counts, in order.")
    description: str = Field(description="What the buffer is for.")

    @model_validator(mode="after")
    def _aligned(self) -> Self:
        """Element sizes must not grow along the sections: a 4-byte section after a 1-byte
        one could start at an offset that is not a multiple of 4."""
        for earlier, later in pairwise(self.sections):
            if ITEMSIZE[later.dtype] > ITEMSIZE[earlier.dtype]:
                raise ValueError(
                    f"{self.kind}: section {later.name} ({later.dtype}) follows smaller "
                    f"elements ({earlier.name}, {earlier.dtype}); larger elements go first"
                )
        return self

    @property
    def header_size(self) -> int:
        """Bytes before the first section: magic, version and counts."""
        return 8 + 4 * len(self.counts)


BUFFER_LAYOUTS: dict[str, BufferLayout] = {
    layout.kind: layout
    for layout in [
        BufferLayout(
            kind="mesh",
            magic="VZMS",
            version=VERSION,
            counts=["V", "F"],
            sections=[
                BufferSection(name="positions", dtype="float32", shape=["V", "3"]),
                BufferSection(name="indices", dtype="uint32", shape=["F", "3"]),
            ],
            description="A triangle mesh in its file's coordinates (place it with the body's "
            "geometry matrix or pose): vertex positions and the vertex indices of triangles.",
        ),
        BufferLayout(
            kind="roadmap",
            magic="VZRM",
            version=VERSION,
            counts=["N", "E"],
            sections=[
                BufferSection(name="positions", dtype="float32", shape=["N", "3"]),
                BufferSection(name="edges", dtype="uint32", shape=["E", "2"]),
                BufferSection(name="components", dtype="uint32", shape=["N"]),
            ],
            description="A roadmap drawn as points and lines: the world position of each "
            "node's anchor body, each connected pair of node rows once, and each node's "
            "connected component numbered by decreasing size (0 = largest).",
        ),
        BufferLayout(
            kind="roadmap_configs",
            magic="VZRC",
            version=VERSION,
            counts=["N", "D"],
            sections=[
                BufferSection(name="configs", dtype="float32", shape=["N", "D"]),
                BufferSection(name="ids", dtype="uint32", shape=["N"]),
            ],
            description="The configuration of each roadmap node (radians, the robot's DOF "
            "order), to draw the robot at a node, and its id in the file (what edits name).",
        ),
        BufferLayout(
            kind="path_frames",
            magic="VZPF",
            version=VERSION,
            counts=["T", "B"],
            sections=[BufferSection(name="poses", dtype="float32", shape=["T", "B", "7"])],
            description="The geometry pose of every scene body (document body order) at each "
            "path frame: position x y z, then quaternion x y z w (three.js order).",
        ),
        BufferLayout(
            kind="roadmap_validity",
            magic="VZRV",
            version=VERSION,
            counts=["N", "E"],
            sections=[
                BufferSection(name="node_valid", dtype="uint8", shape=["N"]),
                BufferSection(name="edge_valid", dtype="uint8", shape=["E"]),
            ],
            description="Whether each roadmap node's configuration is valid and each edge (in "
            "the roadmap buffer's edge order) is valid by the local planner: 1 valid, 0 not. "
            "An edge with an invalid node is invalid.",
        ),
        BufferLayout(
            kind="roadmap_intermediates",
            magic="VZRI",
            version=VERSION,
            counts=["K", "S"],
            sections=[
                BufferSection(name="positions", dtype="float32", shape=["K", "3"]),
                BufferSection(name="segments", dtype="uint32", shape=["S", "2"]),
                BufferSection(name="edges", dtype="uint32", shape=["S"]),
            ],
            description="The roadmap's edges drawn through their intermediate configurations: "
            "the world position of the anchor body (as for the roadmap buffer's nodes) at each "
            "intermediate configuration, edge after edge in the roadmap buffer's edge order; "
            "line segments as index pairs into the roadmap buffer's N node positions followed "
            "by these K points, for each edge with intermediates the polyline from its first "
            "node through them to its second; and the roadmap buffer's edge row of each "
            "segment.",
        ),
    ]
}
