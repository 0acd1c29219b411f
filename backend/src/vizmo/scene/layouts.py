"""The binary buffers the web client reads, described as data.

Every buffer is little-endian: a 4-byte ASCII magic, a uint32 version, one uint32 per count,
then each section as one contiguous C-order array. Every element is 4 bytes, so every section
starts 4-byte aligned and the client can view it as a ``Float32Array``/``Uint32Array`` without
copying. A section's shape names counts (``"N"``) or gives literal sizes (``"3"``).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

VERSION = 1


class BufferSection(BaseModel):
    """One typed array of a buffer."""

    model_config = ConfigDict(frozen=True)

    name: str = Field(description="What the array holds.")
    dtype: Literal["float32", "uint32"] = Field(description="Element type (little-endian).")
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
            sections=[BufferSection(name="configs", dtype="float32", shape=["N", "D"])],
            description="The configuration of each roadmap node (radians, the robot's DOF "
            "order), to draw the robot at a node.",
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
    ]
}
