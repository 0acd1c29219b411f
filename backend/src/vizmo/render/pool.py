"""The renderer: headless Chromium pages kept warm on the web app's render page, drawing one
job each at a time.

Playwright's asyncio API runs on a thread of its own (its event loop), so that any thread or
event loop can hand it a job: :meth:`Renderer.render` waits for the PNG,
:meth:`Renderer.render_async` awaits it. The queue is bounded: beyond ``max_waiting`` jobs at
once a new one is refused (:class:`RendererBusyError`) rather than kept waiting.

Pages are taken from the warm ones or opened when none is left, by the job that needs one,
so a failure to open one is that job's error and never shrinks the pool. A page whose
picture failed in the page's own code (a scene it could not draw) stays; one that crashed,
or whose browser died (also while a page opened for it), is dropped, the browser is started
again when it died, and the job is tried once more on a new page.
"""

from __future__ import annotations

import asyncio
import base64
import contextlib
import threading
import uuid
from collections.abc import Coroutine, Iterator
from pathlib import Path
from typing import Any, TypeVar

from playwright.async_api import Browser, Error, Page, Playwright, Route, async_playwright

from vizmo.render.chromium import CHROMIUM, Backend, chromium_args
from vizmo.render.job import RenderJob
from vizmo.render.site import ORIGIN, answer

READY = "() => ['ready', 'drawn'].includes(document.body.dataset.state)"
PAGE_TIMEOUT_MS = 30_000
"""How long a new page may take to reach the render page's "ready"."""
GONE_POLL = 0.2
"""Seconds between looks at the browser while a page opens."""
T = TypeVar("T")


class RendererBusyError(RuntimeError):
    """Too many pictures are waiting already."""


class RendererUnavailableError(RuntimeError):
    """The renderer cannot draw: no Chromium, no built web app, closed, or a picture that
    failed."""


class _CrashedError(Exception):
    """A page crashed or its browser died under a job (the job may be tried again)."""


class Renderer:
    def __init__(
        self,
        frontend: Path,
        *,
        pages: int = 1,
        movie_pages: int = 1,
        max_waiting: int = 32,
        backend: Backend = Backend.LLVMPIPE,
        timeout: float = 60.0,
        frame_timeout: float = 1.0,
        chromium: Path = CHROMIUM,
    ) -> None:
        self.frontend, self.pages, self.backend = frontend, pages, backend
        self.timeout, self.chromium = timeout, chromium
        self.frame_timeout = frame_timeout
        """What a movie may take beyond ``timeout``, for each of its frames."""
        self.marker = uuid.uuid4().hex
        """Named in Chromium's command line (see :func:`chromium_args`)."""
        self.restarts = 0
        """How many times the browser was started again after it died."""
        self._slots = threading.BoundedSemaphore(max_waiting)
        self._state = threading.Lock()
        self._closed = False
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread: threading.Thread | None = None
        # Used on the loop's thread only (asyncio objects bind to the loop on first use).
        self._jobs: dict[str, RenderJob] = {}
        self._drawing = asyncio.Semaphore(pages)
        self._filming = asyncio.Semaphore(movie_pages)
        """Movies draw on pages of their own (taken from the same warm ones), so that a long
        movie never keeps the pictures waiting."""
        self._spare: list[Page] = []
        self._crashed: set[Page] = set()
        self._launching = asyncio.Lock()
        self._playwright: Playwright | None = None
        self._browser: Browser | None = None
        self._background: set[asyncio.Task[None]] = set()
        """Pages being closed after a timeout (kept, so that they are not collected)."""

    # -- life -------------------------------------------------------------------------

    def start(self) -> None:
        """Chromium and its warm pages started now rather than at the first picture; a
        RendererUnavailableError when they cannot be."""
        self._run(self._warm())

    def close(self) -> None:
        """Chromium stopped; later pictures are refused. Safe to call more than once."""
        with self._state:
            loop, thread = self._loop, self._thread
            self._closed = True
        if loop is None or thread is None:
            return
        try:
            future = asyncio.run_coroutine_threadsafe(self._shutdown(), loop)
            with contextlib.suppress(Exception):  # what is left dies with the process
                future.result(self.timeout)
        finally:
            loop.call_soon_threadsafe(loop.stop)
            thread.join(timeout=10)
            if not thread.is_alive():
                loop.close()

    def __enter__(self) -> Renderer:
        self.start()
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    def _loop_running(self) -> asyncio.AbstractEventLoop:
        with self._state:
            if self._closed:
                raise RendererUnavailableError("the renderer is closed")
            if not (self.frontend / "render.html").is_file():
                missing = self.frontend / "render.html"
                raise RendererUnavailableError(f"the web app is not built: no {missing}")
            if self._loop is None:
                self._loop = asyncio.new_event_loop()
                self._thread = threading.Thread(
                    target=self._loop.run_forever, name="vizmo-render", daemon=True
                )
                self._thread.start()
            return self._loop

    def _run(self, coroutine: Coroutine[Any, Any, T], timeout: float | None = None) -> T:
        limit = self.timeout if timeout is None else timeout
        try:
            loop = self._loop_running()
        except RendererUnavailableError:
            coroutine.close()
            raise
        future = asyncio.run_coroutine_threadsafe(coroutine, loop)
        try:
            return future.result(limit)
        except TimeoutError:
            future.cancel()
            raise RendererUnavailableError(f"no picture within {limit:g} s") from None

    def _time_limit(self, job: RenderJob) -> float:
        frames = 0 if job.movie is None else len(job.movie.frames)
        return self.timeout + frames * self.frame_timeout

    async def _warm(self) -> None:
        async with self._drawing:
            while len(self._spare) < self.pages:
                try:
                    page = await self._new_page()
                except _CrashedError as crash:
                    raise RendererUnavailableError(
                        f"Chromium died as it started: {crash}"
                    ) from None
                self._spare.append(page)

    async def _browser_up(self) -> Browser:
        """The browser, started (again, if it died)."""
        async with self._launching:
            if self._closed:  # a picture that was drawing when close() came
                raise RendererUnavailableError("the renderer is closed")
            if self._browser is not None and self._browser.is_connected():
                return self._browser
            if self._browser is not None:
                self.restarts += 1
                self._spare.clear()  # they died with it
            try:
                if self._playwright is None:
                    self._playwright = await async_playwright().start()
                self._browser = await self._playwright.chromium.launch(
                    executable_path=str(self.chromium),
                    args=chromium_args(self.backend, self.marker),
                    headless=True,
                )
            except Error as error:
                raise RendererUnavailableError(f"Chromium did not start: {error.message}") from None
            return self._browser

    async def _new_page(self) -> Page:
        """A page on the render page; a _CrashedError when the browser died meanwhile (a
        job tries again, in a new one). Playwright may leave a new page pending for ever
        when the browser dies under it, so the browser is watched meanwhile."""
        browser = await self._browser_up()
        opening = asyncio.ensure_future(self._open(browser))
        try:
            while not (await asyncio.wait({opening}, timeout=GONE_POLL))[0]:
                if not browser.is_connected():
                    opening.cancel()
                    raise _CrashedError("the browser died as a page opened")
        except asyncio.CancelledError:
            opening.cancel()
            raise
        return opening.result()

    async def _open(self, browser: Browser) -> Page:
        page: Page | None = None
        try:
            page = await browser.new_page()
            page.on("crash", self._crashed.add)
            await page.route(f"{ORIGIN}/**", self._serve)
            await page.goto(f"{ORIGIN}/render", timeout=PAGE_TIMEOUT_MS)
            await page.wait_for_function(READY, timeout=PAGE_TIMEOUT_MS)
        except Error as error:
            if page is not None:
                await _closed(page)
            if not browser.is_connected():
                raise _CrashedError(error.message) from None
            raise RendererUnavailableError(
                f"the render page did not open: {error.message}"
            ) from None
        except asyncio.CancelledError:  # the picture timed out (or the browser died) meanwhile
            if page is not None:
                await _closed(page)
            raise
        return page

    async def _shutdown(self) -> None:
        if self._browser is not None:
            with contextlib.suppress(Error):  # already gone
                await self._browser.close()
            self._browser = None
        if self._playwright is not None:
            with contextlib.suppress(Error):
                await self._playwright.stop()
            self._playwright = None

    async def _serve(self, route: Route) -> None:
        request = route.request
        path = request.url.removeprefix(ORIGIN).split("?", 1)[0]
        body = request.post_data_buffer or b""
        found = answer(request.method, path, body, self._jobs, self.frontend)
        await route.fulfill(status=found.status, content_type=found.content_type, body=found.body)

    # -- pictures ---------------------------------------------------------------------

    def render(self, job: RenderJob) -> bytes:
        """The PNG of a job (its movie, for a movie job), waited for on this thread."""
        with self._slot():
            return _decoded(self._run(self._draw(job), self._time_limit(job)), job.media_type)

    async def render_async(self, job: RenderJob) -> bytes:
        """:meth:`render` awaited on the caller's event loop (no thread of it blocked)."""
        with self._slot():
            loop = self._loop_running()
            future = asyncio.run_coroutine_threadsafe(self._draw(job), loop)
            limit = self._time_limit(job)
            try:
                data_url = await asyncio.wait_for(asyncio.wrap_future(future), limit)
            except TimeoutError:
                future.cancel()
                raise RendererUnavailableError(f"no picture within {limit:g} s") from None
            return _decoded(data_url, job.media_type)

    @contextlib.contextmanager
    def _slot(self) -> Iterator[None]:
        if not self._slots.acquire(blocking=False):
            raise RendererBusyError("too many pictures are waiting: try again shortly")
        try:
            yield
        finally:
            self._slots.release()

    async def _draw(self, job: RenderJob) -> str:
        drawing = uuid.uuid4().hex  # its own id: one job may be drawn twice at once
        self._jobs[drawing] = job
        try:
            async with self._drawing if job.movie is None else self._filming:
                try:
                    return await self._on_a_page(job, drawing)
                except _CrashedError:  # once more, on a new page (in a new browser if it died)
                    try:
                        return await self._on_a_page(job, drawing)
                    except _CrashedError as crash:
                        raise RendererUnavailableError(f"the picture failed: {crash}") from None
        finally:
            del self._jobs[drawing]

    async def _on_a_page(self, job: RenderJob, drawing: str) -> str:
        page = self._spare.pop() if self._spare else await self._new_page()
        try:
            result: str = await page.evaluate("r => window.__vizmoRender(r)", job.request(drawing))
        except Error as error:
            if page in self._crashed or page.is_closed() or not _connected(self._browser):
                self._crashed.discard(page)
                await _closed(page)
                raise _CrashedError(error.message) from None
            self._spare.append(page)  # the scene failed, not the page
            raise RendererUnavailableError(f"the picture failed: {error.message}") from None
        except asyncio.CancelledError:  # timed out: the page may hang, it is not kept
            closing = asyncio.get_running_loop().create_task(_closed(page))
            self._background.add(closing)
            closing.add_done_callback(self._background.discard)
            raise
        self._spare.append(page)
        return result


def _connected(browser: Browser | None) -> bool:
    return browser is not None and browser.is_connected()


def _decoded(data_url: str, media_type: str) -> bytes:
    prefix = f"data:{media_type};base64,"
    if not data_url.startswith(prefix):
        raise RendererUnavailableError(f"the render page gave no {media_type}")
    return base64.b64decode(data_url.removeprefix(prefix))


async def _closed(page: Page) -> None:
    with contextlib.suppress(Error):  # crashed already
        await page.close()
