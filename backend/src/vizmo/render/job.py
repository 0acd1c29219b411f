"""What one picture needs: the scene as the render page takes it (the document, and its
buffers named by URLs that the renderer serves from memory), the environment (for the
waypoint markers' kinematics), and how to frame and size it."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any, Literal, get_args

from vizmo.model import Environment, Path, QuerySet, Roadmap
from vizmo.scene import (
    encode_mesh,
    encode_roadmap_configs,
    path_buffer,
    roadmap_buffer,
    roadmap_intermediates_buffer,
    scene_document,
)
from vizmo.scene.roadmap_index import RoadmapIndex

MovieFormat = Literal["mp4", "webm"]
MEDIA_TYPES = {"mp4": "video/mp4", "webm": "video/webm"}
MAX_MOVIE_FRAMES = 1800
"""A minute at 30 frames a second."""
Camera = Literal["front", "back", "left", "right", "top", "bottom", "iso"]
"""The camera presets of the render page."""
CAMERAS: tuple[str, ...] = get_args(Camera)
MAX_SIDE = 8192
"""The largest width or height the render page draws."""


@dataclass(frozen=True)
class View:
    """How a picture is framed: its size in pixels, the camera preset (None: the scene's
    fit), the path frame shown, and what is drawn."""

    width: int = 1280
    height: int = 720
    camera: Camera | None = None
    frame: int = 0
    roadmap: bool = True
    ghosts: bool = True
    labels: bool = True
    grid: bool = True

    def __post_init__(self) -> None:
        if not (1 <= self.width <= MAX_SIDE and 1 <= self.height <= MAX_SIDE):
            raise ValueError(f"a picture is 1 to {MAX_SIDE} pixels a side")
        if self.camera is not None and self.camera not in CAMERAS:
            raise ValueError(f"camera must be one of {', '.join(CAMERAS)}")
        if self.frame < 0:
            raise ValueError("the frame is a number from 0")


@dataclass(frozen=True)
class CameraState:
    """A camera as the render page takes it: where it is, what it looks at, its up direction
    and vertical field of view in degrees."""

    position: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    fov: float = 45.0

    def request(self) -> dict[str, Any]:
        return {"position": self.position, "target": self.target, "up": self.up, "fov": self.fov}


@dataclass(frozen=True)
class Movie:
    """A movie in place of a picture: movie frame i shows path frame ``frames[i]``, through
    ``cameras[i]`` when cameras are given (else the view's camera throughout). The page
    encodes it (H.264 in MP4, VP9 in WebM, by WebCodecs); its sides are rounded to even.
    Without ``antialias`` (4x multisampling) a frame takes about 0.75 of the time in software
    GL."""

    format: MovieFormat
    fps: float
    frames: tuple[int, ...]
    cameras: tuple[CameraState, ...] | None = None
    antialias: bool = True

    def __post_init__(self) -> None:
        if self.format not in MEDIA_TYPES:
            raise ValueError(f"a movie is one of {', '.join(MEDIA_TYPES)}")
        if not 1 <= self.fps <= 60:
            raise ValueError("a movie has 1 to 60 frames a second")
        if not 1 <= len(self.frames) <= MAX_MOVIE_FRAMES:
            raise ValueError(f"a movie has 1 to {MAX_MOVIE_FRAMES} frames")
        if min(self.frames) < 0:
            raise ValueError("a movie's path frames are numbers from 0")
        if self.cameras is not None and len(self.cameras) != len(self.frames):
            raise ValueError(f"{len(self.frames)} frames but {len(self.cameras)} cameras")

    @property
    def media_type(self) -> str:
        return MEDIA_TYPES[self.format]

    def request(self) -> dict[str, Any]:
        request: dict[str, Any] = {
            "format": self.format,
            "fps": self.fps,
            "frames": self.frames,
            "antialias": self.antialias,
        }
        if self.cameras is not None:
            request["cameras"] = [c.request() for c in self.cameras]
        return request


@dataclass(frozen=True)
class RenderJob:
    environment: Environment
    document: dict[str, Any]
    blobs: dict[str, bytes]
    """Buffer name -> bytes; each drawing's request names them (see :meth:`request`)."""
    buffers: dict[str, Any]
    view: View
    movie: Movie | None = None

    scene_key: str = field(init=False)
    """A digest of what the scene is (its document and buffers): a page that drew this
    scene last draws another view of it without loading it again. Computed when the job is
    made, on the caller's thread rather than the renderer's."""

    def __post_init__(self) -> None:
        digest = hashlib.sha256(json.dumps(self.document, sort_keys=True).encode())
        digest.update(json.dumps(self.buffers, sort_keys=True).encode())
        for name in sorted(self.blobs):
            digest.update(f"{name}:{len(self.blobs[name])}:".encode())
            digest.update(self.blobs[name])
        object.__setattr__(self, "scene_key", digest.hexdigest())  # frozen

    @property
    def media_type(self) -> str:
        """What the page gives back: a PNG, or the movie's MP4 or WebM."""
        return "image/png" if self.movie is None else self.movie.media_type

    def request(self, drawing: str) -> dict[str, Any]:
        """The render page's request (``window.__vizmoRender``) for one drawing of the job:
        the scene given whole, its buffers at ``/blob/{drawing}/{name}``; the drawing's id
        stands for the workspace, so that the markers' kinematics calls name it."""

        def url(name: str) -> str:
            return f"/blob/{drawing}/{name}"

        buffers = {
            "meshes": {key: url(name) for key, name in self.buffers["meshes"].items()},
            **{
                k: (None if v is None else url(v)) for k, v in self.buffers.items() if k != "meshes"
            },
        }
        view = self.view
        request: dict[str, Any] = {
            "workspace": drawing,
            "scene": {"document": self.document, "buffers": buffers, "files": {"env": "scene"}},
            "sceneKey": self.scene_key,
            "width": view.width,
            "height": view.height,
            "frame": view.frame,
            "roadmap": view.roadmap,
            "ghosts": view.ghosts,
            "labels": view.labels,
            "grid": view.grid,
        }
        if view.camera is not None:
            request["camera"] = view.camera
        if self.movie is not None:
            request["movie"] = self.movie.request()
        return request


def scene_job(
    environment: Environment,
    *,
    roadmap: Roadmap | None = None,
    path: Path | None = None,
    queries: QuerySet | None = None,
    view: View | None = None,
    movie: Movie | None = None,
) -> RenderJob:
    """The job of drawing an environment with what is shown over it (the same document and
    buffers the scene routes serve); a ValueError when they do not fit together."""
    try:
        document = scene_document(environment, queries=queries, roadmap=roadmap, path=path)
    except KeyError as error:  # a mesh or a place the environment does not have
        raise ValueError(str(error)) from None
    blobs: dict[str, bytes] = {}
    meshes: dict[str, str] = {}
    for k, mesh in enumerate(document.meshes):
        meshes[mesh.key] = f"mesh{k}"
        blobs[f"mesh{k}"] = encode_mesh(environment.meshes[mesh.key])
    buffers: dict[str, Any] = {
        "meshes": meshes,
        "roadmap": None,
        "roadmap_configs": None,
        "roadmap_intermediates": None,
        "path": None,
    }
    if roadmap is not None:
        blobs["roadmap"] = roadmap_buffer(environment, roadmap)
        blobs["roadmap_configs"] = encode_roadmap_configs(roadmap.configs, roadmap.ids)
        buffers |= {"roadmap": "roadmap", "roadmap_configs": "roadmap_configs"}
        if len(roadmap.intermediates):
            index = RoadmapIndex.of(roadmap)
            blobs["roadmap_intermediates"] = roadmap_intermediates_buffer(
                environment, roadmap, index
            )
            buffers["roadmap_intermediates"] = "roadmap_intermediates"
    if path is not None:
        blobs["path"] = path_buffer(environment, path)
        buffers["path"] = "path"
    return RenderJob(
        environment=environment,
        document=document.model_dump(mode="json"),
        blobs=blobs,
        buffers=buffers,
        view=view or View(),
        movie=movie,
    )
