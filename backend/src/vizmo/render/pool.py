"""The renderer: headless Chromium pages kept warm on the web app's render page, drawing one
job each at a time.

Playwright's asyncio API runs on a thread of its own (its event loop), so that any thread,
a FastAPI worker or a command, can hand it a job and wait. The queue is bounded: beyond
``max_waiting`` jobs at once a new one is refused (:class:`RendererBusyError`) rather than kept
waiting. A page that crashes is replaced, and a browser that dies is started again, for the
next job; the job that met the failure is tried once more on the new page or browser.
"""

from __future__ import annotations

import asyncio
import base64
import contextlib
import dataclasses
import threading
import uuid
from concurrent.futures import TimeoutError as FutureTimeout
from pathlib import Path
from typing import Any

from playwright.async_api import Browser, Error, Page, Playwright, Route, async_playwright

from vizmo.render.chromium import CHROMIUM, Backend, chromium_args
from vizmo.render.job import RenderJob
from vizmo.render.site import ORIGIN, answer

READY = "() => document.body.dataset.state === 'ready' || document.body.dataset.state === 'drawn'"
PNG = "data:image/png;base64,"


class RendererBusyError(RuntimeError):
    """Too many pictures are waiting already."""


class RendererUnavailableError(RuntimeError):
    """The renderer cannot draw: no Chromium, no built web app, or a picture that failed."""


class Renderer:
    def __init__(
        self,
        frontend: Path,
        *,
        pages: int = 1,
        max_waiting: int = 32,
        backend: Backend = Backend.LLVMPIPE,
        timeout: float = 60.0,
        chromium: Path = CHROMIUM,
    ) -> None:
        self.frontend, self.pages, self.backend = frontend, pages, backend
        self.timeout, self.chromium = timeout, chromium
        self.marker = uuid.uuid4().hex
        """Named in Chromium's command line (see :func:`chromium_args`)."""
        self._slots = threading.BoundedSemaphore(max_waiting)
        self._jobs: dict[str, RenderJob] = {}
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._loop.run_forever, daemon=True)
        self._lock = threading.Lock()
        self._started = False
        self._playwright: Playwright | None = None
        self._browser: Browser | None = None
        self._idle: asyncio.Queue[Page] = asyncio.Queue()
        self._restarting = asyncio.Lock()
        self.restarts = 0
        """How many times the browser was started again after it died."""

    # -- life -------------------------------------------------------------------------

    def start(self) -> None:
        """Start Chromium and its pages (a RendererUnavailableError when it cannot)."""
        with self._lock:
            if self._started:
                return
            if not (self.frontend / "render.html").is_file():
                raise RendererUnavailableError(
                    f"the web app is not built: no {self.frontend}/render.html"
                )
            if not self._thread.is_alive():
                self._thread.start()
            self._call(self._launch())
            self._started = True

    def close(self) -> None:
        with self._lock:
            if self._thread.is_alive():
                self._call(self._shutdown())
                self._loop.call_soon_threadsafe(self._loop.stop)
                self._thread.join(timeout=10)
            self._started = False

    def __enter__(self) -> Renderer:
        self.start()
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    def _call(self, coroutine: Any) -> Any:
        future = asyncio.run_coroutine_threadsafe(coroutine, self._loop)
        try:
            return future.result(self.timeout)
        except FutureTimeout:
            future.cancel()
            raise RendererUnavailableError(f"no picture within {self.timeout:g} s") from None

    async def _launch(self) -> None:
        await self._start_browser()
        for _ in range(self.pages):
            self._idle.put_nowait(await self._open_page())

    async def _start_browser(self) -> None:
        if self._playwright is None:
            self._playwright = await async_playwright().start()
        try:
            self._browser = await self._playwright.chromium.launch(
                executable_path=str(self.chromium),
                args=chromium_args(self.backend, self.marker),
                headless=True,
            )
        except Error as error:
            raise RendererUnavailableError(f"Chromium did not start: {error.message}") from None

    async def _open_page(self) -> Page:
        assert self._browser is not None
        page = await self._browser.new_page()
        await page.route(f"{ORIGIN}/**", self._serve)
        await page.goto(f"{ORIGIN}/render")
        await page.wait_for_function(READY)
        return page

    async def _shutdown(self) -> None:
        if self._browser is not None:
            with contextlib.suppress(Error):  # already gone
                await self._browser.close()
            self._browser = None
        if self._playwright is not None:
            await self._playwright.stop()
            self._playwright = None

    async def _serve(self, route: Route) -> None:
        request = route.request
        path = request.url.removeprefix(ORIGIN).split("?", 1)[0]
        found = answer(
            request.method, path, request.post_data_buffer or b"", self._jobs, self.frontend
        )
        await route.fulfill(status=found.status, content_type=found.content_type, body=found.body)

    # -- pictures ---------------------------------------------------------------------

    def render(self, job: RenderJob) -> bytes:
        """The PNG of a job, from any thread; RendererBusyError when too many wait already."""
        if not self._slots.acquire(blocking=False):
            raise RendererBusyError("too many pictures are waiting: try again shortly")
        try:
            self.start()
            data_url: str = self._call(self._draw(job))
        finally:
            self._slots.release()
        if not data_url.startswith(PNG):
            raise RendererUnavailableError("the render page gave no PNG")
        return base64.b64decode(data_url.removeprefix(PNG))

    async def _draw(self, asked: RenderJob) -> str:
        job = dataclasses.replace(asked, id=uuid.uuid4().hex)  # one job drawn twice at once
        self._jobs[job.id] = job
        try:
            try:
                return await self._on_a_page(job)
            except Error:  # its page or the browser died under it: once more, on a new page
                return await self._on_a_page(job)
        except Error as error:
            raise RendererUnavailableError(f"the picture failed: {error.message}") from None
        finally:
            del self._jobs[job.id]

    async def _on_a_page(self, job: RenderJob) -> str:
        page = await self._idle.get()
        try:
            result: str = await page.evaluate("r => window.__vizmoRender(r)", job.request())
        except Error:
            await self._replace(page)
            raise
        except asyncio.CancelledError:  # timed out: the page may hang, a new one comes
            self._loop.create_task(self._replace(page))
            raise
        self._idle.put_nowait(page)
        return result

    async def _replace(self, page: Page) -> None:
        """A new page in the pool in place of one that failed, the browser started again
        first when it died."""
        await _closed(page)
        async with self._restarting:
            if self._browser is None or not self._browser.is_connected():
                self.restarts += 1
                await self._start_browser()
        self._idle.put_nowait(await self._open_page())


async def _closed(page: Page) -> None:
    with contextlib.suppress(Error):  # crashed already
        await page.close()
