"""The server-side renderer: real PNGs of real scenes from the web app's render page in
Debian's Chromium (llvmpipe), many at once, a bounded queue, a browser killed and back, and
the requests its pages make answered in-process."""

from __future__ import annotations

import asyncio
import dataclasses
import io
import json
import subprocess
import sys
import threading
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from tests.movies import Mp4Track, decoded_frames, mp4_track, webm_codec
from vizmo.api.settings import SOURCE_FRONTEND
from vizmo.demo.scenes import crossing, narrow, write_demo
from vizmo.render import (
    Renderer,
    RendererBusyError,
    RendererUnavailableError,
    View,
    scene_job,
)
from vizmo.render.cache import PictureCache
from vizmo.render.job import CameraState, Movie
from vizmo.render.site import Answer, answer

ROBOT = np.array([255, 140, 0])
"""The narrow demo's robot colour (1, 0.55, 0), lit."""


@pytest.fixture(scope="module")
def renderer() -> Iterator[Renderer]:
    with Renderer(SOURCE_FRONTEND, max_waiting=32) as started:
        yield started


def picture(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def orange(pixels: np.ndarray) -> int:
    """Pixels of the robot's hue: red high, green about half of it, blue low."""
    r, g, b = (pixels[..., k].astype(float) for k in range(3))
    return int(((r > 120) & (g > 0.35 * r) & (g < 0.75 * r) & (b < 0.3 * r)).sum())


def test_a_scene_is_drawn_as_a_real_picture(renderer: Renderer) -> None:
    demo = narrow()
    job = scene_job(demo.environment, queries=demo.queries, view=View(640, 360, camera="iso"))
    pixels = picture(renderer.render(job))
    assert pixels.shape == (360, 640, 3)
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 50  # not a blank canvas
    # The query's markers: the robot drawn at its start and at its goal, in its colour; without
    # the query it stands at rest, hidden between the plates.
    bare = picture(renderer.render(scene_job(demo.environment, view=job.view)))
    assert orange(pixels) > 30 and orange(pixels) > 3 * orange(bare)


def test_twenty_pictures_at_once_all_come(renderer: Renderer) -> None:
    demo = crossing()
    jobs = [
        scene_job(demo.environment, path=demo.path, view=View(320, 180, frame=k * 5))
        for k in range(20)
    ]
    with ThreadPoolExecutor(20) as pool:
        pngs = list(pool.map(renderer.render, jobs))
    assert all(picture(png).shape == (180, 320, 3) for png in pngs)
    assert len({png for png in pngs}) > 1  # the door moved between the frames


def test_beyond_the_queue_a_picture_is_refused() -> None:
    demo = narrow()
    job = scene_job(demo.environment, view=View(320, 180))
    with Renderer(SOURCE_FRONTEND, max_waiting=2) as small:
        small.render(job)  # warm
        barrier = threading.Barrier(6)
        outcomes: list[str] = []

        def one() -> None:
            barrier.wait()
            try:
                small.render(job)
                outcomes.append("drawn")
            except RendererBusyError:
                outcomes.append("busy")

        threads = [threading.Thread(target=one) for _ in range(6)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    assert outcomes.count("drawn") >= 1 and outcomes.count("busy") >= 1


def test_a_scene_the_page_cannot_draw_fails_alone(renderer: Renderer) -> None:
    demo = narrow()
    good = scene_job(demo.environment, view=View(64, 48))
    broken = dataclasses.replace(good, blobs={})  # its buffers are not there: 404s
    with pytest.raises(RendererUnavailableError, match="the picture failed"):
        renderer.render(broken)
    restarts = renderer.restarts
    assert picture(renderer.render(good)).shape == (48, 64, 3)  # the same page, still warm
    assert renderer.restarts == restarts


def test_a_picture_is_awaited_on_the_callers_loop(renderer: Renderer) -> None:
    job = scene_job(narrow().environment, view=View(64, 48))
    assert picture(asyncio.run(renderer.render_async(job))).shape == (48, 64, 3)


def test_a_killed_browser_is_started_again(renderer: Renderer) -> None:
    demo = narrow()
    job = scene_job(demo.environment, view=View(320, 180))
    renderer.render(job)
    before = renderer.restarts
    killed = subprocess.run(["pkill", "-9", "-f", f"vizmo-renderer={renderer.marker}"], check=False)
    assert killed.returncode == 0, "no Chromium of this renderer was running"
    assert picture(renderer.render(job)).shape == (180, 320, 3)
    assert renderer.restarts == before + 1


def test_what_cannot_draw_says_so(tmp_path: Path) -> None:
    job = scene_job(narrow().environment, view=View(64, 48))
    unbuilt, missing = Renderer(tmp_path), Renderer(SOURCE_FRONTEND, chromium=tmp_path / "none")
    try:
        with pytest.raises(RendererUnavailableError, match="not built"):
            unbuilt.render(job)
        with pytest.raises(RendererUnavailableError, match="Chromium did not start"):
            missing.render(job)
    finally:
        unbuilt.close()
        missing.close()
    with pytest.raises(RendererUnavailableError, match="closed"):
        missing.render(job)
    with pytest.raises(ValueError, match="1 to 8192 pixels"):
        View(0, 10)
    with pytest.raises(ValueError, match="camera must be one of"):
        View(camera="sideways")  # type: ignore[arg-type]


def test_the_pages_requests_are_answered_in_process() -> None:
    demo = narrow()
    job = scene_job(demo.environment, queries=demo.queries)
    jobs = {"d1": job}
    page = answer("GET", "/render", b"", jobs, SOURCE_FRONTEND)
    assert page.status == 200 and b"<html" in page.body.lower()
    assert answer("GET", "/assets/../render.html", b"", jobs, SOURCE_FRONTEND).status == 404
    blob = answer("GET", "/blob/d1/mesh0", b"", jobs, SOURCE_FRONTEND)
    assert blob.status == 200 and blob.body == job.blobs["mesh0"]
    assert answer("GET", "/blob/nope/mesh0", b"", jobs, SOURCE_FRONTEND).status == 404
    url = "/api/v1/workspaces/d1/compute/kinematics"
    posed = answer(
        "POST", url, json.dumps({"robots": {"0": [[0.0] * 6]}}).encode(), jobs, SOURCE_FRONTEND
    )
    assert posed.status == 200 and json.loads(posed.body)["bodies"] == ["robot/0"]
    bad = answer("POST", url, b'{"robots": {"0": [[1, 2]]}}', jobs, SOURCE_FRONTEND)
    assert bad.status == 422


def test_vizmo_snapshot_writes_a_png(tmp_path: Path) -> None:
    write_demo(crossing(), tmp_path)
    folder = tmp_path / "crossing"
    out = tmp_path / "crossing.png"
    command = [sys.executable, "-m", "vizmo.cli", "snapshot", str(folder / "crossing.env")]
    command += ["--path", str(folder / "crossing.path"), "--query", str(folder / "crossing.query")]
    done = subprocess.run(
        [*command, "--size", "400x300", "--out", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["bytes"] == out.stat().st_size
    assert picture(out.read_bytes()).shape == (300, 400, 3)
    wrong = subprocess.run(
        [*command, "--size", "400", "--out", str(out)], capture_output=True, text=True, check=False
    )
    assert wrong.returncode == 2 and "expected WIDTHxHEIGHT" in wrong.stderr
    misfit = subprocess.run(
        [*command, "--frame", "-1", "--out", str(out)], capture_output=True, text=True, check=False
    )
    assert misfit.returncode == 2 and "the frame is a number from 0" in misfit.stderr


def test_the_picture_cache_keeps_the_most_recent_within_its_budget() -> None:
    cache = PictureCache(max_bytes=10)
    cache.put("a", b"aaaa")
    cache.put("b", b"bbbb")
    assert cache.get("a") == b"aaaa"  # now the most recent
    cache.put("c", b"cccc")  # 12 bytes: the least recent, "b", goes
    assert (cache.get("a"), cache.get("b"), cache.get("c")) == (b"aaaa", None, b"cccc")
    cache.put("huge", b"x" * 11)
    assert cache.get("huge") is None and cache.get("c") == b"cccc"


def test_a_movie_is_the_path_playing_frame_by_frame(renderer: Renderer) -> None:
    demo = crossing()  # the door slides across the corridor while the robot goes down it
    frames = (0, 33, 66, 99)
    view = View(320, 180, camera="iso", ghosts=False)
    webm = Movie("webm", 10, frames)
    movie = renderer.render(scene_job(demo.environment, path=demo.path, view=view, movie=webm))
    assert webm_codec(movie) == "V_VP9"
    # Chromium's player shows, at each movie frame's time, the picture of its path frame: of
    # the four pictures, the nearest to each movie frame is its own.
    shown = [picture(png) for png in decoded_frames(movie, "video/webm", [0.05, 0.15, 0.25, 0.35])]
    pictures = [
        picture(
            renderer.render(
                scene_job(
                    demo.environment,
                    path=demo.path,
                    view=View(320, 180, camera="iso", ghosts=False, frame=f),
                )
            )
        )
        for f in frames
    ]
    for k, frame in enumerate(shown):
        assert frame.shape == (180, 320, 3)
        differences = [np.abs(frame.astype(int) - p).mean() for p in pictures]
        assert int(np.argmin(differences)) == k and differences[k] < 4, differences
    mp4 = Movie("mp4", 25, tuple(range(0, 100, 4)), antialias=False)
    track = mp4_track(
        renderer.render(scene_job(demo.environment, path=demo.path, view=View(321, 181), movie=mp4))
    )
    assert track == Mp4Track(codec="avc1", width=322, height=182, frames=25)  # even sides


def test_a_movie_that_cannot_be_is_refused() -> None:
    with pytest.raises(ValueError, match="one of mp4, webm"):
        Movie("gif", 10, (0,))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="1 to 1800 frames"):
        Movie("mp4", 10, ())
    with pytest.raises(ValueError, match="2 frames but 1 cameras"):
        Movie("mp4", 10, (0, 1), cameras=(CameraState((0, 0, 1), (0, 0, 0)),))
    with pytest.raises(ValueError, match="1 to 60 frames a second"):
        Movie("mp4", 0, (0,))


def test_vizmo_snapshot_writes_a_movie_of_the_path(tmp_path: Path) -> None:
    write_demo(crossing(), tmp_path)
    folder = tmp_path / "crossing"
    command = [sys.executable, "-m", "vizmo.cli", "snapshot", str(folder / "crossing.env")]
    out = tmp_path / "crossing.mp4"
    done = subprocess.run(
        [*command, "--path", str(folder / "crossing.path"), "--size", "320x240"]
        + ["--frame", "10", "--every", "10", "--fps", "12", "--out", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["frames"] == 9  # frames 10, 20, ... 90 of 100
    assert mp4_track(out.read_bytes()) == Mp4Track("avc1", 320, 240, 9)
    pathless = subprocess.run(
        [*command, "--out", str(tmp_path / "x.webm")], capture_output=True, text=True, check=False
    )
    assert pathless.returncode == 2 and "a movie plays a path: give --path" in pathless.stderr


def test_another_view_of_the_scene_drawn_last_is_drawn_as_if_loaded_anew(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    demo, other = crossing(), narrow()
    view = View(320, 180, ghosts=False)
    job = scene_job(demo.environment, path=demo.path, view=view)
    later = scene_job(demo.environment, path=demo.path, view=dataclasses.replace(view, frame=50))
    fetched: list[str] = []

    def counted(method: str, path: str, *rest: Any) -> Answer:
        fetched.append(path)
        return answer(method, path, *rest)

    monkeypatch.setattr("vizmo.render.pool.answer", counted)
    with Renderer(SOURCE_FRONTEND) as one_page:
        loaded = one_page.render(job)
        assert any(p.startswith("/blob/") for p in fetched)
        fetched.clear()
        assert one_page.render(job) == loaded  # the scene kept: the same picture
        moved = one_page.render(later)
        assert fetched == []  # and nothing of it fetched again
        assert moved != loaded
        one_page.render(scene_job(other.environment, queries=other.queries, view=view))
        assert one_page.render(later) == moved  # loaded anew after another scene
        assert one_page.render(job) == loaded  # and the frame and camera fit go back
        # A movie seen through cameras of their own (a wider field of view) leaves the
        # camera of the pictures after it as it was.
        wide = CameraState((0.0, -5.0, 5.0), (0.0, 0.0, 0.0), fov=70.0)
        movie = Movie("webm", 10, (0, 1), cameras=(wide, wide))
        one_page.render(scene_job(demo.environment, path=demo.path, view=view, movie=movie))
        assert one_page.render(job) == loaded
    assert job.scene_key == later.scene_key != scene_job(other.environment).scene_key
