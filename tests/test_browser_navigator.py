"""The navigator page in Debian's Chromium against a real ``vizmo serve`` (the demo campus
seeded): places clicked on the map, the routes drawn and told, the bus chosen, and a campus
made public opening without a login."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from playwright.sync_api import Browser, Page

from tests.browser import (
    VIEWPORT,
    ApiClient,
    assert_policy_kept,
    chromium,
    log_in,
    watched_context,
)
from tests.servers import Served, vizmo_serve

PASSWORD = "navigator-admin-pw"


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    with vizmo_serve(tmp_path_factory.mktemp("navigator"), PASSWORD) as served:
        yield served


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    with chromium() as launched:
        yield launched


def click_campus(page: Page, x: float, y: float) -> None:
    """A click on the map at campus point (x, y) (metres, y north)."""
    at = page.evaluate(
        """([x, y]) => {
            const svg = document.querySelector('[data-testid=campus-map]');
            const p = new DOMPoint(x - Number(svg.dataset.x0), Number(svg.dataset.y1) - y);
            const s = p.matrixTransform(svg.getScreenCTM());
            return [s.x, s.y];
        }""",
        [x, y],
    )
    page.mouse.click(at[0], at[1])


def cards(page: Page) -> list[str]:
    return page.locator("[data-testid=route-card]").all_inner_texts()


def test_routes_are_found_by_clicking_places_and_told(browser: Browser, server: Served) -> None:
    context = watched_context(browser, viewport=VIEWPORT)
    page = context.new_page()
    log_in(page, server.url, "admin", PASSWORD)
    page.get_by_text("Campus navigator").click()
    page.locator("[data-testid=campus-map]").wait_for()
    click_campus(page, 100, 90)  # inside the Library
    page.locator("[data-testid=marker-A]").wait_for()
    click_campus(page, 320, 235)  # inside the Stadium
    page.locator("[data-testid=route-card]").first.wait_for()
    assert cards(page)[0].startswith("Walk: 440 m")
    directions = page.locator("[data-testid=directions]")
    assert directions.get_by_text("Arrive at Stadium").count() == 1
    page.get_by_text("Bus", exact=True).click()
    page.wait_for_function(
        "() => [...document.querySelectorAll('[data-testid=route-card]')]"
        ".some(c => c.innerText.startsWith('Walk and bus'))"
    )
    assert cards(page)[0].startswith("Walk and bus: 440 m") and len(cards(page)) == 2
    assert directions.get_by_text("Board the Campus Loop bus at Library Stop").count() == 1
    assert page.locator("[data-testid=chosen-route] path").count() == 3  # walk, bus, walk
    page.locator("[data-testid=route-card]").nth(1).click()
    page.wait_for_function(
        "() => document.querySelectorAll('[data-testid=chosen-route] path').length === 1"
    )
    assert directions.get_by_text("Board the Campus Loop bus at Library Stop").count() == 0
    # The chosen route drawn in 3D by the server's renderer.
    page.get_by_text("Picture", exact=True).click()
    page.wait_for_function(
        "() => { const i = document.querySelector('[data-testid=route-picture]');"
        " return i && i.complete && i.naturalWidth === 1280; }",
        timeout=60_000,
    )
    # And as a movie, the camera following the traveller, playing in the page.
    page.get_by_text("Movie", exact=True).click()
    page.wait_for_function(
        "() => { const v = document.querySelector('[data-testid=route-movie]');"
        " return v && v.readyState >= 2 && v.videoWidth === 960 && v.duration >= 4; }",
        timeout=120_000,
    )
    assert_policy_kept(page)  # the blob: picture and movie among what the page loaded
    context.close()


def test_a_public_campus_opens_without_a_login(browser: Browser, server: Served) -> None:
    context = watched_context(browser, viewport=VIEWPORT)
    page = context.new_page()
    page.goto(f"{server.url}/navigator")
    page.get_by_text("No campus is open to everyone").wait_for()
    assert page.get_by_role("link", name="Log in").count() == 1
    admin = ApiClient(server.url, "admin", PASSWORD)
    try:
        made = admin.client.put("/navigator/campuses/Demo campus/public", json={"public": True})
        assert made.status_code == 200, made.text
        page.reload()
        page.locator("[data-testid=campus-map]").wait_for()
        click_campus(page, 100, 90)
        click_campus(page, 100, 240)  # Hilltop Hall
        page.locator("[data-testid=directions]").get_by_text(
            "Take Hill Stairs", exact=False
        ).wait_for()
    finally:
        admin.client.put("/navigator/campuses/Demo campus/public", json={"public": False})
        admin.close()
        context.close()
