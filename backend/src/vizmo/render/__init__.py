"""Server-side pictures: a pool of warm headless Chromium pages that draw scenes with the
web app's own render page (one renderer draws everything), for ``vizmo snapshot``, the
snapshot route and the navigator's route images."""

from vizmo.render.job import CAMERAS, RenderJob, View, scene_job
from vizmo.render.pool import Renderer, RendererBusyError, RendererUnavailableError

__all__ = [
    "CAMERAS",
    "RenderJob",
    "Renderer",
    "RendererBusyError",
    "RendererUnavailableError",
    "View",
    "scene_job",
]
