"""What the render pages' requests get, answered in-process (the pages load a made-up origin
that never reaches the network; HTTPS, so that the page is a secure context, which WebCodecs'
movie encoding needs): the web app's render page and assets from its build, each
job's buffers from memory, and the kinematics of a job's waypoints (the markers), by the
same function as the compute route's."""

from __future__ import annotations

import json
import mimetypes
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vizmo.render.job import RenderJob
from vizmo.scene.positions import posed_bodies

ORIGIN = "https://vizmo.render"
PAGE = "render.html"


@dataclass(frozen=True)
class Answer:
    status: int
    content_type: str
    body: bytes


def _json(status: int, value: object) -> Answer:
    return Answer(status, "application/json", json.dumps(value).encode())


def _not_found(what: str) -> Answer:
    return _json(404, {"error": "not_found", "message": f"no {what}"})


def _kinematics(job: RenderJob, body: bytes) -> Answer:
    count = len(job.environment.robots)
    try:
        asked = json.loads(body)
        robots = {
            int(k): np.asarray(rows, np.float64).reshape(len(rows), -1)
            for k, rows in asked["robots"].items()
        }
        if not robots or any(not 0 <= k < count for k in robots):
            raise ValueError(f"robots are numbered 0 to {count - 1}")
        names, matrices = posed_bodies(job.environment, robots, {})
    except (ValueError, KeyError, TypeError, AttributeError) as error:
        return _json(422, {"error": "invalid", "message": str(error)})
    return _json(200, {"bodies": names, "matrices": matrices.tolist()})


def answer(
    method: str, path: str, body: bytes, jobs: Mapping[str, RenderJob], frontend: Path
) -> Answer:
    """The answer to a render page's request for ``path`` (the URL's path)."""
    if path in ("/render", f"/{PAGE}"):
        return Answer(200, "text/html", (frontend / PAGE).read_bytes())
    if path.startswith("/assets/"):
        assets = (frontend / "assets").resolve()
        file = (assets / path.removeprefix("/assets/")).resolve()
        if not file.is_relative_to(assets) or not file.is_file():
            return _not_found(f"asset {path}")
        kind = mimetypes.guess_type(file.name)[0] or "application/octet-stream"
        return Answer(200, kind, file.read_bytes())
    parts = path.strip("/").split("/")
    if len(parts) == 3 and parts[0] == "blob":
        job = jobs.get(parts[1])
        blob = None if job is None else job.blobs.get(parts[2])
        if blob is None:
            return _not_found(f"buffer {path}")
        return Answer(200, "application/octet-stream", blob)
    if method == "POST" and len(parts) == 6 and parts[-2:] == ["compute", "kinematics"]:
        job = jobs.get(parts[3])
        return _not_found(f"job {parts[3]}") if job is None else _kinematics(job, body)
    return _not_found(path)
