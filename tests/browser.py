"""Browser tests' parts: Debian's Chromium driven by Playwright (never a downloaded browser),
started with the flags of the developers' guide (WebGL through Mesa llvmpipe, no GPU), and a
page logged in to a real ``vizmo serve``."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx2
from playwright.sync_api import Browser, BrowserContext, Page, sync_playwright

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--use-gl=angle",
    "--use-angle=gl-egl",
    "--ignore-gpu-blocklist",
]
VIEWPORT = {"width": 1280, "height": 800}
READY_TIMEOUT_MS = 60_000


@contextmanager
def chromium() -> Iterator[Browser]:
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True
        )
        try:
            yield browser
        finally:
            browser.close()


WATCH_POLICY = """window.__policyViolations = [];
document.addEventListener("securitypolicyviolation", (e) => {
  window.__policyViolations.push(`${e.violatedDirective} ${e.blockedURI}`);
});"""
"""Keeps what a page's Content-Security-Policy refused, for :func:`assert_policy_kept`."""


def watched_context(browser: Browser, **options: Any) -> BrowserContext:
    """A browser context whose every page is watched for what its security policy refuses
    (the browser tests make their contexts with it)."""
    context = browser.new_context(**options)
    context.add_init_script(WATCH_POLICY)
    return context


def assert_policy_kept(page: Page) -> None:
    """That the page was watched (see :func:`watched_context`) and its policy refused
    nothing."""
    refused = page.evaluate("() => window.__policyViolations ?? null")
    assert refused is not None, "the page is not watched: make its context with watched_context"
    assert refused == [], f"the security policy refused: {refused}"


def log_in(page: Page, url: str, username: str, password: str) -> None:
    """Logs in through the login page, as a person would."""
    page.goto(f"{url}/login")
    page.fill("input[name=username]", username)
    page.fill("input[name=password]", password)
    page.click("button[type=submit]")
    page.wait_for_selector("[data-testid=workspaces] a")


def scene_report(page: Page, **query: Any) -> dict[str, Any]:
    """What the app's test hook reports about the scene on screen."""
    report: dict[str, Any] = page.evaluate("query => window.__vizmoTest(query)", query)
    return report


def wait_ready(page: Page) -> dict[str, Any]:
    """Waits until the scene is loaded and drawn (and its error, if any, is reported)."""
    page.wait_for_function(
        "() => { const r = window.__vizmoTest && window.__vizmoTest();"
        " return r && (r.error || (r.ready && r.firstFrameMs !== null)); }",
        timeout=READY_TIMEOUT_MS,
    )
    report = scene_report(page)
    assert report["error"] is None, report["error"]
    assert_policy_kept(page)
    return report


class ApiClient:
    """The API as a script sees it: logged in with the session cookie and the CSRF header."""

    def __init__(self, url: str, username: str, password: str) -> None:
        self.client = httpx2.Client(base_url=f"{url}/api/v1", timeout=60)
        response = self.client.post(
            "/auth/login", json={"username": username, "password": password}
        )
        response.raise_for_status()
        self.client.headers["X-CSRF-Token"] = self.client.cookies["vizmo_csrf"]

    def workspaces(self) -> dict[str, str]:
        """Name -> id of the caller's workspaces."""
        return {w["name"]: w["id"] for w in self.client.get("/workspaces").json()}

    def create(self, name: str, files: dict[str, bytes]) -> str:
        workspace: str = self.client.post("/workspaces", json={"name": name}).json()["id"]
        uploads = [("files", (path, data)) for path, data in files.items()]
        self.client.post(f"/workspaces/{workspace}/files", files=uploads).raise_for_status()
        return workspace

    def scene(self, workspace: str, **opened: str) -> dict[str, Any]:
        response = self.client.get(f"/workspaces/{workspace}/scene", params=opened)
        response.raise_for_status()
        scene: dict[str, Any] = response.json()
        return scene

    def close(self) -> None:
        self.client.close()
