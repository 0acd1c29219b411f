"""What a movie file holds, read by the tests: an MP4's video track (its codec, size and
frame count, from the ISO boxes), a WebM's EBML header and codec, and a movie's frames
decoded by Chromium's own player, as PNGs."""

from __future__ import annotations

import base64
import struct
import uuid
from collections.abc import Iterator
from dataclasses import dataclass

from playwright.sync_api import sync_playwright

from vizmo.render.chromium import CHROMIUM, Backend, chromium_args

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


DECODE = """async ([url, times]) => {
  const video = document.createElement("video");
  video.muted = true;
  video.src = url;
  await new Promise((ok, fail) => {
    video.onloadeddata = ok;
    video.onerror = () => fail(new Error("no video"));
  });
  const canvas = document.createElement("canvas");
  canvas.width = video.videoWidth;
  canvas.height = video.videoHeight;
  const pictures = [];
  for (const time of times) {
    video.currentTime = time;
    await new Promise((ok) => { video.onseeked = ok; });
    canvas.getContext("2d").drawImage(video, 0, 0);
    pictures.push(canvas.toDataURL("image/png"));
  }
  return pictures;
}"""


def decoded_frames(data: bytes, media_type: str, times: list[float]) -> list[bytes]:
    """PNGs of a movie at the given times (seconds), as Chromium plays it."""
    url = f"data:{media_type};base64,{base64.b64encode(data).decode()}"
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=str(CHROMIUM), args=chromium_args(Backend.LLVMPIPE, uuid.uuid4().hex)
        )
        try:
            page = browser.new_page()
            urls: list[str] = page.evaluate(DECODE, [url, times])
        finally:
            browser.close()
    return [base64.b64decode(u.split(",", 1)[1]) for u in urls]
