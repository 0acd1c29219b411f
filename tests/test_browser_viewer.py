"""The viewer in Debian's Chromium against a real ``vizmo serve``: log in, open each demo and
compare what is drawn with the scene document, the roadmap's component colors and a colliding
body's red on screen, the timeline, snapshots, movies (decoded with PyAV), uploads, pairing and
the render-only page."""

from __future__ import annotations

import base64
import io
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import av
import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import Browser, BrowserContext, Page

from tests.api_support import scene_files
from tests.browser import (
    VIEWPORT,
    ApiClient,
    chromium,
    log_in,
    scene_report,
    wait_ready,
    watched_context,
)
from tests.samples_roadmap import hand_map_file
from tests.servers import Served, vizmo_serve
from vizmo.demo.scenes import narrow
from vizmo.formats import path as path_format
from vizmo.formats import roadmap as roadmap_format
from vizmo.model import Path as RobotPath
from vizmo.model import Roadmap

PASSWORD = "browser-admin-pw"
INVALID = "#ff1a8c"
"""The color of invalid nodes and edges (frontend/src/scene/colors.ts)."""
DEMOS = ["narrow", "arm", "maze"]
"""The demos planned with a roadmap (crossing comes with a hand-made path and no map)."""
THROUGH_PLATES = [
    [0.0, 0.0, 0.0, 0, 0, 0],  # in the slot: valid
    [0.0, 0.75, 0.0, 0, 0, 0],  # in the upper plate
    [0.0, -0.75, 0.0, 0, 0, 0],  # in the lower plate
    [0.0, 2.5, 0.0, 0, 0, 0],  # above the plates: valid
    [0.0, 2.5, 0.0, 0, 0, 0],
]
"""Frames 1 and 2 collide (robot and a plate: two red bodies); the others are free."""
TWO_PARTS = np.array(
    [[-6, -3, -4, 0, 0, 0], [-6, -3, 4, 0, 0, 0], [-6, -3.5, 0, 0, 0, 0]]
    + [[6, -3, -4, 0, 0, 0], [6, -3, 4, 0, 0, 0], [6, -3.5, 0, 0, 0, 0], [6, -3, 0, 0, 0, 0]],
    float,
)
"""Two clusters of nodes on either side of the plates, in front of them as the camera first
looks: the roadmap's two components (4 nodes, then 3)."""
CHECKED = [[0.0, 0.0, 0.0, 0, 0, 0], [0.0, 0.75, 0.0, 0, 0, 0], [0.0, 2.5, 0.0, 0, 0, 0]]
"""In the slot (valid), in the upper plate (invalid), above the plates (valid): the edge to
the node in the plate is invalid, and so is the one from the slot up through the plate."""
TWO_EDGES = np.array([[0, 1], [1, 2], [3, 4], [4, 5], [5, 6], [6, 3]])


def _test_files() -> dict[str, bytes]:
    environment = narrow().environment
    files = dict(scene_files())
    files["through.path"] = path_format.dumps(
        RobotPath(configs={0: np.array(THROUGH_PLATES, float)}), environment
    ).encode()
    # Fewer nodes in the first cluster than in the second: component 0 is the larger one.
    roadmap = Roadmap.from_arrays(np.arange(7), TWO_PARTS, TWO_EDGES, env_file="two.env")
    files["two.map"] = roadmap_format.dumps(roadmap, environment).encode()
    files["two.env"] = files["narrow.env"]
    files["hand.map"] = hand_map_file()
    checked = Roadmap.from_arrays(
        np.arange(3), np.array(CHECKED, float), np.array([[0, 1], [0, 2]]), env_file="narrow.env"
    )
    files["checked.map"] = roadmap_format.dumps(checked, environment).encode()
    return files


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    with vizmo_serve(tmp_path_factory.mktemp("browser"), PASSWORD) as served:
        yield served


@pytest.fixture(scope="module")
def api(server: Served) -> Iterator[ApiClient]:
    client = ApiClient(server.url, "admin", PASSWORD)
    yield client
    client.close()


@pytest.fixture(scope="module")
def workspaces(api: ApiClient) -> dict[str, str]:
    """The demos' ids by name, and ``tests``: the narrow scene with extra files."""
    return api.workspaces() | {"tests": api.create("tests", _test_files())}


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    with chromium() as launched:
        yield launched


@pytest.fixture(scope="module")
def logged_in(browser: Browser, server: Served) -> dict[str, Any]:
    """The storage state (cookies) of a login through the login page."""
    context = watched_context(browser, viewport=VIEWPORT)
    page = context.new_page()
    log_in(page, server.url, "admin", PASSWORD)
    state: dict[str, Any] = context.storage_state()  # type: ignore[assignment]
    context.close()
    return state


@pytest.fixture
def context(browser: Browser, logged_in: dict[str, Any]) -> Iterator[BrowserContext]:
    made = watched_context(
        browser,
        viewport=VIEWPORT,
        storage_state=logged_in,
        accept_downloads=True,
    )
    yield made
    made.close()


@pytest.fixture
def page(context: BrowserContext) -> Page:
    opened = context.new_page()
    errors: list[str] = []
    opened.on("pageerror", lambda error: errors.append(str(error)))
    opened.set_default_timeout(30_000)
    return opened


def open_scene(page: Page, server: Served, workspace: str, **opened: str) -> dict[str, Any]:
    query = "&".join(f"{key}={value}" for key, value in opened.items())
    page.goto(f"{server.url}/workspaces/{workspace}" + (f"?{query}" if query else ""))
    return wait_ready(page)


def view_pixels(page: Page) -> np.ndarray:
    """The view's canvas as an (H, W, 3) uint8 array (what is on screen)."""
    png = page.locator("canvas[data-vizmo=view]").screenshot()
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def pixels_near(image: np.ndarray, hex_color: str, tolerance: int = 40) -> int:
    target = np.array([int(hex_color[i : i + 2], 16) for i in (1, 3, 5)])
    return int((np.abs(image.astype(int) - target).max(axis=2) <= tolerance).sum())


def red_pixels(image: np.ndarray) -> int:
    r, g, b = (image[..., k].astype(int) for k in range(3))
    return int(((r > 150) & (g < 50) & (b < 50)).sum())


def test_logging_in_lists_the_demo_workspaces(browser: Browser, server: Served) -> None:
    context = watched_context(browser, viewport=VIEWPORT)
    page = context.new_page()
    page.goto(f"{server.url}/workspaces")
    page.wait_for_selector("input[name=password]")  # not logged in: the login page
    log_in(page, server.url, "admin", PASSWORD)
    names = page.locator("[data-testid=workspaces] a").all_inner_texts()
    assert set(DEMOS) <= set(names)
    context.close()


@pytest.mark.parametrize("demo", DEMOS)
def test_each_demo_draws_its_files(
    page: Page, server: Served, api: ApiClient, workspaces: dict[str, str], demo: str
) -> None:
    report = open_scene(page, server, workspaces[demo])
    document = api.scene(workspaces[demo])["document"]
    assert report["bodies"] == report["visibleBodies"] == len(document["bodies"])
    roadmap, path = document["roadmap"], document["path"]
    assert report["roadmapNodes"] == report["drawnNodes"] == roadmap["nodes"]
    assert report["roadmapEdges"] == report["drawnEdges"] == roadmap["edges"]
    assert report["components"] == roadmap["components"]
    assert report["pathFrames"] == path["frames"] and report["ghosts"] > 0
    waypoints = sum(len(w) for q in document["queries"] for w in q["waypoints"].values())
    # The markers need the robot's poses at the waypoints, asked for after the first frame.
    page.wait_for_function(f"() => window.__vizmoTest().queryMarkers === {waypoints}")
    assert scene_report(page)["labels"] == waypoints
    assert report["colliding"] == 0
    labels = page.locator(".vizmo-label").all_inner_texts()
    assert labels[0] == "S" and labels[-1] == "G"
    hud = page.locator("[data-testid=hud]").inner_text()
    assert f"{roadmap['nodes']} nodes" in hud and document["bodies"][0]["name"] != ""


def test_components_are_drawn_in_their_colors(
    page: Page, server: Served, workspaces: dict[str, str]
) -> None:
    report = open_scene(page, server, workspaces["tests"], env="two.env", map="two.map")
    assert report["components"] == 2 and report["roadmapNodes"] == 7
    first, second = report["componentColors"][:2]
    assert first != second
    # Points are drawn in their exact colors (boxes are shaded by the lights).
    page.get_by_text("Roadmap (7 nodes)").click()
    page.get_by_text("points", exact=True).click()
    page.wait_for_timeout(200)
    image = view_pixels(page)
    assert pixels_near(image, first) > 30 and pixels_near(image, second) > 30
    page.get_by_role("button", name="Random colors").click()
    page.wait_for_function("old => window.__vizmoTest().componentColors[0] !== old", arg=first)
    recolored = scene_report(page)["componentColors"][0]
    page.wait_for_timeout(200)
    assert pixels_near(view_pixels(page), recolored) > 30


def test_a_colliding_body_turns_red_on_its_frames(
    page: Page, server: Served, workspaces: dict[str, str]
) -> None:
    open_scene(page, server, workspaces["tests"], env="narrow.env", path="through.path")
    marks = page.locator("[data-testid=collision-marks]")
    page.wait_for_function(
        "() => document.querySelector('[data-testid=collision-marks]').dataset.count === '1'"
    )
    assert marks.locator("span").count() == 1
    assert scene_report(page)["collidingFrames"] == 2
    before = red_pixels(view_pixels(page))
    go_to = page.get_by_label("Go to frame")
    go_to.fill("2")
    go_to.press("Enter")
    page.wait_for_function("() => window.__vizmoTest().frame === 1")
    report = scene_report(page)
    assert report["colliding"] == 2
    page.wait_for_timeout(200)
    assert red_pixels(view_pixels(page)) > before + 500
    go_to.fill("4")
    go_to.press("Enter")
    page.wait_for_function("() => window.__vizmoTest().frame === 3")
    assert scene_report(page)["colliding"] == 0


def test_the_timeline_scrubs_and_plays(
    page: Page, server: Served, workspaces: dict[str, str]
) -> None:
    report = open_scene(page, server, workspaces["narrow"])
    last = report["pathFrames"] - 1
    thumb = page.get_by_role("slider", name="Frame")
    thumb.focus()
    thumb.press("End")
    page.wait_for_function(f"() => window.__vizmoTest().frame === {last}")
    thumb.press("Home")
    page.wait_for_function("() => window.__vizmoTest().frame === 0")
    page.get_by_role("button", name="Step forward").click()
    page.wait_for_function("() => window.__vizmoTest().frame === 1")
    page.get_by_role("button", name="Play", exact=True).click()
    page.wait_for_function("() => window.__vizmoTest().playing")
    page.wait_for_function(
        f"() => !window.__vizmoTest().playing && window.__vizmoTest().frame === {last}"
    )
    page.get_by_role("button", name="First frame").click()
    page.wait_for_function("() => window.__vizmoTest().frame === 0")


def download(page: Page, click: Any) -> bytes:
    with page.expect_download(timeout=120_000) as started:
        click()
    saved = started.value.path()
    assert saved is not None
    return Path(saved).read_bytes()


@pytest.mark.parametrize("container", ["mp4", "webm"])
def test_a_movie_records_every_kth_frame_and_decodes(
    page: Page, server: Served, workspaces: dict[str, str], container: str
) -> None:
    report = open_scene(page, server, workspaces["narrow"])
    page.get_by_role("button", name="Movie").click()
    dialog = page.get_by_role("dialog")
    dialog.get_by_label("Format").click()
    page.get_by_role("option", name=container).click()
    dialog.get_by_label("Width").fill("320")
    dialog.get_by_label("Height").fill("240")
    dialog.get_by_label("Every k-th path frame").fill("5")
    expected = math.ceil(report["pathFrames"] / 5)
    data = download(page, lambda: dialog.get_by_role("button", name="Record").click())
    with av.open(io.BytesIO(data), mode="r") as movie:
        stream = movie.streams.video[0]
        frames = [frame.to_ndarray(format="rgb24") for frame in movie.decode(stream)]
    assert len(frames) == expected
    assert frames[0].shape == (240, 320, 3)
    assert not np.array_equal(frames[0], frames[-1])  # the robot moved
    assert scene_report(page)["movie"] == {
        "frames": expected,
        "bytes": len(data),
        "type": f"video/{container}",
    }


def test_a_snapshot_is_drawn_at_the_chosen_size(
    page: Page, server: Served, workspaces: dict[str, str]
) -> None:
    open_scene(page, server, workspaces["narrow"])
    page.get_by_role("button", name="Snapshot").click()
    dialog = page.get_by_role("dialog")
    dialog.get_by_label("Width").fill("640")
    dialog.get_by_label("Height").fill("360")
    data = download(page, lambda: dialog.get_by_role("button", name="Save PNG").click())
    image = np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))
    assert image.shape == (360, 640, 3)
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50  # a scene, not a blank


def test_uploading_adds_the_files(
    page: Page, server: Served, api: ApiClient, workspaces: dict[str, str], tmp_path: Path
) -> None:
    open_scene(page, server, workspaces["tests"])
    page.get_by_role("button", name="Upload").click()
    dialog = page.get_by_role("dialog")
    upload = tmp_path / "extra.query"
    upload.write_bytes(scene_files()["narrow.query"])
    dialog.locator("input[type=file]:not([webkitdirectory])").set_input_files(str(upload))
    dialog.get_by_text("Uploaded 1 file.").wait_for()
    listed = api.client.get(f"/workspaces/{workspaces['tests']}/files").json()
    assert "extra.query" in {f["path"] for f in listed}


def test_choosing_an_environment_pairs_files_of_its_name(
    page: Page, server: Served, workspaces: dict[str, str]
) -> None:
    open_scene(page, server, workspaces["tests"], env="narrow.env")
    page.get_by_role("button", name="Open").click()
    dialog = page.get_by_role("dialog")
    dialog.get_by_label("Environment").click()
    page.get_by_role("option", name="two.env").click()
    assert dialog.get_by_label("Roadmap").input_value() == "two.map"
    dialog.get_by_role("button", name="Open").click()
    page.wait_for_url("**map=two.map**")
    page.wait_for_function("() => window.__vizmoTest().roadmapNodes === 7")


def test_the_render_page_draws_a_scene_without_ui(
    page: Page, server: Served, workspaces: dict[str, str]
) -> None:
    workspace = workspaces["narrow"]
    page.goto(f"{server.url}/render?workspace={workspace}&width=400&height=300&camera=top")
    page.wait_for_selector("body[data-state=drawn]")
    report = scene_report(page)
    assert report["bodies"] == 3 and report["roadmapNodes"] > 0
    assert page.locator("button").count() == 0
    png = page.evaluate(
        "r => window.__vizmoRender(r)",
        {"workspace": workspace, "files": {"env": "narrow.env"}, "width": 320, "height": 200},
    )
    image = Image.open(io.BytesIO(base64.b64decode(png.split(",", 1)[1])))
    assert image.size == (320, 200)
    assert scene_report(page)["roadmapNodes"] == 0  # that request named no roadmap
    page.goto(f"{server.url}/render?workspace={workspace}&width=0")
    page.wait_for_selector("body[data-state=error]")
    assert "size" in scene_report(page)["error"]


def test_picking_a_node_shows_its_properties(
    page: Page, server: Served, workspaces: dict[str, str]
) -> None:
    open_scene(page, server, workspaces["tests"], env="two.env", map="two.map")
    (x, y) = scene_report(page, nodes=[2])["nodesOnScreen"][0]
    box = page.locator("canvas[data-vizmo=view]").bounding_box()
    assert box is not None
    page.mouse.click(box["x"] + x, box["y"] + y)
    page.wait_for_function("() => window.__vizmoTest().selection?.kind === 'node'")
    row = scene_report(page)["selection"]["row"]
    properties = page.locator("[data-testid=node-properties]")
    properties.get_by_text(f"Node {row}").wait_for()  # the file's ids are the rows here
    text = properties.inner_text()
    component = 0 if row >= 3 else 1  # the second cluster (rows 3-6) is the larger
    assert f"component\n{component}" in text or f"component\t{component}" in text, text
    assert "degree" in text and "x=" in text


def test_an_edge_animates_the_robot_along_it(
    page: Page, server: Served, workspaces: dict[str, str]
) -> None:
    open_scene(page, server, workspaces["tests"], env="two.env", map="two.map")
    page.get_by_text("Roadmap (7 nodes)").click()  # opens its list of components
    page.get_by_text("Component 1 (3)").click()
    page.get_by_role("button", name="Show only this component").click()
    page.wait_for_function("() => window.__vizmoTest().drawnEdges === 2")
    ends = scene_report(page, nodes=[0, 1])["nodesOnScreen"]
    box = page.locator("canvas[data-vizmo=view]").bounding_box()
    assert box is not None
    # A quarter of the way from node 0 to node 1: away from node 2, beside the edge's middle.
    point = [0.75 * ends[0][k] + 0.25 * ends[1][k] for k in range(2)]
    page.mouse.click(box["x"] + point[0], box["y"] + point[1])
    page.wait_for_function("() => window.__vizmoTest().selection?.kind === 'edge'")
    assert scene_report(page)["selection"]["row"] == 0
    page.get_by_role("button", name="Animate the robot along it").click()
    page.wait_for_function("() => window.__vizmoTest().pathFrames > 1")
    try:
        page.wait_for_function(
            "() => !window.__vizmoTest().playing && window.__vizmoTest().frame > 0"
        )
    except Exception as error:
        report = {k: v for k, v in scene_report(page).items() if k != "frameTimes"}
        raise AssertionError(f"the edge did not play to its end: {report}") from error


def test_nodes_drawn_as_robots(page: Page, server: Served, workspaces: dict[str, str]) -> None:
    open_scene(page, server, workspaces["tests"], env="two.env", map="two.map")
    page.get_by_text("Roadmap (7 nodes)").click()
    page.get_by_text("points", exact=True).click()
    page.wait_for_timeout(200)
    points = view_pixels(page)
    page.get_by_text("robots", exact=True).click()
    page.wait_for_function("() => window.__vizmoTest().nodeRobots === 7")
    page.wait_for_timeout(200)
    # Seven cubes of the robot's size where there were seven points.
    changed = (np.abs(view_pixels(page).astype(int) - points).max(axis=2) > 30).sum()
    assert changed > 2000


def test_the_cspace_plot_shares_the_selection(
    page: Page, server: Served, workspaces: dict[str, str]
) -> None:
    open_scene(page, server, workspaces["tests"], env="two.env", map="two.map")
    page.get_by_role("button", name="C-space").click()
    page.wait_for_function("() => window.__vizmoTest().cspace?.drawnEdges === 6")
    plot = page.locator("[data-testid=cspace-plot]")
    # The dialog scales in and centres itself as its content settles, and the plot fits its
    # view to the canvas once the dialog has its size: wait until both stay put.
    seen = None
    for _ in range(50):
        now = (plot.bounding_box(), scene_report(page, nodes=[5])["cspace"]["nodesOnPlot"][0])
        if now == seen:
            break
        seen = now
        page.wait_for_timeout(150)
    assert seen is not None
    box, place = seen
    assert box is not None and place is not None
    page.mouse.click(box["x"] + place[0], box["y"] + place[1])
    try:
        page.wait_for_function(
            "() => { const s = window.__vizmoTest().selection;"
            " return s?.kind === 'node' && s.row === 5; }"
        )
    except Exception as error:
        report = scene_report(page, nodes=[5])
        found = {"selection": report["selection"], "cspace": report["cspace"], "box": box}
        message = f"the click on node 5 of the plot selected nothing: {found}"
        raise AssertionError(message) from error


def test_edges_run_through_their_intermediate_configurations(
    page: Page, server: Served, workspaces: dict[str, str]
) -> None:
    report = open_scene(page, server, workspaces["tests"], env="narrow.env", map="hand.map")
    # hand.map: five connected pairs, two of them through intermediates (tests/samples_roadmap)
    assert report["roadmapEdges"] == report["drawnEdges"] == 5
    assert report["curvedEdges"] == 2


def test_collision_check_marks_invalid_nodes_and_edges(
    page: Page, server: Served, workspaces: dict[str, str]
) -> None:
    open_scene(page, server, workspaces["tests"], env="narrow.env", map="checked.map")
    assert scene_report(page)["invalidNodes"] == 0
    page.get_by_role("button", name="Collision check").click()
    page.wait_for_function("() => window.__vizmoTest().invalidNodes === 1")
    assert scene_report(page)["invalidEdges"] == 2
    page.get_by_text("Roadmap (3 nodes)").click()
    page.get_by_text("1 nodes, 2 edges").wait_for()
    page.wait_for_timeout(200)
    assert pixels_near(view_pixels(page), INVALID) > 20
