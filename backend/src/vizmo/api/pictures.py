"""A picture from the server's renderer, for a route: awaited on the route's event loop, its
refusals as the API's errors (503: busy, with ``Retry-After``, or no renderer)."""

from __future__ import annotations

from vizmo.render import RendererBusyError, RendererUnavailableError, RenderJob

from .problems import ApiError
from .services import Services


async def drawn(services: Services, job: RenderJob) -> bytes:
    try:
        return await services.renderer().render_async(job)
    except RendererBusyError as error:
        raise ApiError(503, "busy", str(error), headers={"Retry-After": "1"}) from None
    except RendererUnavailableError as error:
        raise ApiError(503, "no_renderer", str(error)) from None
