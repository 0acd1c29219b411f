"""What a movie file holds, read by the tests: an MP4's video track (its codec, size and
frame count, from the ISO boxes), a WebM's EBML header and codec, and a movie's frames
decoded by FFmpeg, as PNGs."""

from __future__ import annotations

import io
import struct
from collections.abc import Iterator
from dataclasses import dataclass

import av
from PIL import Image

EBML = b"\x1a\x45\xdf\xa3"


def _boxes(data: bytes, start: int, end: int) -> Iterator[tuple[bytes, int, int]]:
    """(type, payload start, end) of each box in ``data[start:end]``."""
    at = start
    while at + 8 <= end:
        size, kind = struct.unpack(">I4s", data[at : at + 8])
        header = 8
        if size == 1:
            size, header = struct.unpack(">Q", data[at + 8 : at + 16])[0], 16
        elif size == 0:
            size = end - at
        if size < header:
            raise ValueError(f"a box of {size} bytes at {at}")
        yield kind, at + header, at + size
        at += size


def _box(data: bytes, path: str) -> tuple[int, int]:
    start, end = 0, len(data)
    for name in path.split("/"):
        start, end = next((s, e) for k, s, e in _boxes(data, start, end) if k == name.encode())
    return start, end


@dataclass(frozen=True)
class Mp4Track:
    codec: str
    width: int
    height: int
    frames: int


def mp4_track(data: bytes) -> Mp4Track:
    """The first track of an MP4 (a movie of one video track)."""
    assert data[4:8] == b"ftyp", "not an MP4"
    _, end = _box(data, "moov/trak/tkhd")
    width, height = struct.unpack(">II", data[end - 8 : end])
    stbl = "moov/trak/mdia/minf/stbl"
    sizes, _ = _box(data, f"{stbl}/stsz")
    count = struct.unpack(">I", data[sizes + 8 : sizes + 12])[0]
    entries, _ = _box(data, f"{stbl}/stsd")
    codec = data[entries + 12 : entries + 16].decode("latin-1")
    return Mp4Track(codec=codec, width=width >> 16, height=height >> 16, frames=count)


def webm_codec(data: bytes) -> str:
    """The video codec a WebM names (its CodecID, e.g. V_VP9)."""
    assert data[:4] == EBML and b"webm" in data[:64], "not a WebM"
    found = data.find(b"V_VP")
    assert found > 0, "no VP8/VP9 track"
    return data[found : found + 5].decode()


def decoded_frames(data: bytes, media_type: str, times: list[float]) -> list[bytes]:
    """PNGs of a movie's frames shown at the given times (seconds): for each, the last frame
    that starts by then, decoded by FFmpeg (PyAV), whatever the machine's speed."""
    assert media_type in ("video/mp4", "video/webm"), media_type
    with av.open(io.BytesIO(data), mode="r") as container:
        stream = container.streams.video[0]
        frames = [
            (float(f.time or 0.0), f.to_ndarray(format="rgb24")) for f in container.decode(stream)
        ]
    pictures = []
    for time in times:
        shown = [pixels for start, pixels in frames if start <= time + 1e-9]
        assert shown, f"no frame by {time} s"
        out = io.BytesIO()
        Image.fromarray(shown[-1]).save(out, format="PNG")
        pictures.append(out.getvalue())
    return pictures
