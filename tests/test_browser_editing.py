"""Editing in Debian's Chromium against a real ``vizmo serve``: an obstacle dragged into the
robot turns it red and undo clears it; a node put inside an obstacle is marked invalid; an edge
through an obstacle is refused (a free one added); a joint slider moves its link; a save that
``vizmo info`` reads back; two people seeing each other's edits within a second; a stale save
meeting the conflict dialog. Each test edits a workspace of its own (drafts are shared in a
workspace)."""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from playwright.sync_api import Browser, BrowserContext, Page

from tests.api_support import crossing_files, scene_files
from tests.browser import (
    VIEWPORT,
    ApiClient,
    chromium,
    log_in,
    scene_report,
    wait_ready,
    watched_context,
)
from tests.servers import Served, vizmo_serve

PASSWORD = "editing-admin-pw"
SECOND = ("bob", "editing-bob-pw")
VIZMO = Path(sys.executable).with_name("vizmo")
_names = itertools.count(1)


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    with vizmo_serve(tmp_path_factory.mktemp("editing"), PASSWORD) as served:
        yield served


@pytest.fixture(scope="module")
def api(server: Served) -> Iterator[ApiClient]:
    client = ApiClient(server.url, "admin", PASSWORD)
    made = client.client.post("/users", json={"username": SECOND[0], "password": SECOND[1]})
    assert made.status_code == 201, made.text
    yield client
    client.close()


@pytest.fixture
def workspace(api: ApiClient) -> str:
    """A new workspace with the narrow scene (robot between two plates, a two-node roadmap),
    bob an editor of it."""
    made = api.create(f"editing-{next(_names)}", scene_files())
    member = api.client.put(f"/workspaces/{made}/members/{SECOND[0]}", json={"role": "editor"})
    assert member.status_code == 200, member.text
    return made


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    with chromium() as launched:
        yield launched


def _context(browser: Browser, server: Served, username: str, password: str) -> BrowserContext:
    context = watched_context(browser, viewport=VIEWPORT)
    page = context.new_page()
    log_in(page, server.url, username, password)
    page.close()
    return context


@pytest.fixture
def context(browser: Browser, server: Served) -> Iterator[BrowserContext]:
    made = _context(browser, server, "admin", PASSWORD)
    yield made
    made.close()


def _page(context: BrowserContext) -> Page:
    page = context.new_page()
    page.set_default_timeout(30_000)
    return page


def open_scene(page: Page, server: Served, workspace: str, **opened: str) -> dict[str, Any]:
    query = "&".join(f"{key}={value}" for key, value in opened.items())
    page.goto(f"{server.url}/workspaces/{workspace}?{query}")
    return wait_ready(page)


def wait_report(page: Page, condition: str, timeout: float = 15_000) -> dict[str, Any]:
    """Waits until ``condition`` (JS over the report ``r``) holds; the report then."""
    page.wait_for_function(
        f"() => {{ const r = window.__vizmoTest(); return {condition}; }}", timeout=timeout
    )
    return scene_report(page)


def drag(page: Page, start: list[float], moves: list[tuple[float, float]]) -> None:
    """Presses at ``start`` (view pixels), moves by each offset in turn, releases."""
    box = page.locator("canvas[data-vizmo=view]").bounding_box()
    assert box is not None
    x, y = box["x"] + start[0], box["y"] + start[1]
    page.mouse.move(x, y)
    page.mouse.down()
    for dx, dy in moves:
        page.mouse.move(x + dx, y + dy)
        page.wait_for_timeout(40)


def set_dof(page: Page, name: str, value: float) -> None:
    field = page.get_by_label(f"DOF {name}", exact=True)
    field.fill(str(value))
    field.press("Enter")


def click_node(page: Page, row: int, *, shift: bool = False) -> None:
    x, y = scene_report(page, nodes=[row])["nodesOnScreen"][0]
    box = page.locator("canvas[data-vizmo=view]").bounding_box()
    assert box is not None
    if shift:
        page.keyboard.down("Shift")
    page.mouse.click(box["x"] + x, box["y"] + y)
    if shift:
        page.keyboard.up("Shift")


def add_node_at(page: Page, y: float) -> None:
    """The robot's pose moved to height ``y``, then a node added there."""
    nodes = scene_report(page)["roadmapNodes"]
    page.get_by_text("Robot 0", exact=True).click()
    set_dof(page, "y", y)
    page.get_by_role("button", name="Add a node here").click()
    wait_report(page, f"r.roadmapNodes === {nodes + 1}")


def test_an_obstacle_dragged_into_the_robot_turns_it_red_and_undo_clears_it(
    context: BrowserContext, server: Served, workspace: str
) -> None:
    page = _page(context)
    assert open_scene(page, server, workspace, env="narrow.env")["colliding"] == 0
    page.get_by_text("Obstacle 1", exact=True).click()
    start = wait_report(page, "r.gizmoAt !== null", timeout=30_000)["gizmoAt"]
    plate = scene_report(page, bodies=[1])["bodyPositions"][0]
    drag(page, start, [(0, -6 * k) for k in range(1, 12)])
    # Live collision while dragging: the robot and the plate are red before the release.
    wait_report(page, "r.colliding === 2")
    page.mouse.up()
    page.get_by_role("button", name="Save (1)").wait_for()  # the edit, applied and shown
    moved = wait_report(page, "r.colliding === 2 && r.gizmo")
    assert scene_report(page, bodies=[1])["bodyPositions"][0] != plate
    page.locator("canvas[data-vizmo=view]").focus()
    page.keyboard.press("Control+z")
    wait_report(page, "r.colliding === 0")
    assert scene_report(page, bodies=[1])["bodyPositions"][0] == pytest.approx(plate)
    assert moved["bodies"] == 3


def test_a_node_put_inside_an_obstacle_is_kept_and_marked_invalid(
    context: BrowserContext, server: Served, workspace: str
) -> None:
    page = _page(context)
    assert (
        open_scene(page, server, workspace, env="narrow.env", map="narrow.map")["invalidNodes"] == 0
    )
    page.get_by_text("Robot 0", exact=True).click()
    set_dof(page, "y", 0.75)
    # The pose editor checks the robot where it is put: in the upper plate.
    live = page.locator("[data-testid=live-collision]")
    live.get_by_text("obstacle/1", exact=False).wait_for()
    page.get_by_role("button", name="Add a node here").click()
    report = wait_report(page, "r.roadmapNodes === 3 && r.invalidNodes === 1")
    assert report["drawnNodes"] == 3


def test_an_edge_through_an_obstacle_is_refused_and_a_free_one_added(
    context: BrowserContext, server: Served, workspace: str
) -> None:
    page = _page(context)
    open_scene(page, server, workspace, env="narrow.env", map="narrow.map")
    add_node_at(page, 3.0)  # node 2, above the upper plate; node 0 is in the slot below it
    click_node(page, 0)
    click_node(page, 2, shift=True)
    page.get_by_role("button", name="Connect the two").click()
    alert = page.get_by_role("alert")
    alert.wait_for()
    assert "collides" in alert.inner_text() and "it was not added" in alert.inner_text()
    assert scene_report(page)["roadmapEdges"] == 1
    click_node(page, 1)  # the goal, away from the plates
    click_node(page, 2, shift=True)
    page.get_by_role("button", name="Connect the two").click()
    wait_report(page, "r.roadmapEdges === 2")


def test_a_joint_slider_moves_its_link(
    context: BrowserContext, server: Served, api: ApiClient
) -> None:
    page = _page(context)
    open_scene(page, server, api.workspaces()["arm"], env="arm.env")
    links = [1, 2, 3]
    before = scene_report(page, bodies=links)["bodyPositions"]
    page.get_by_text("Robot 0", exact=True).click()
    slider = page.get_by_role("slider", name="slider j1")
    slider.focus()
    for _ in range(20):
        slider.press("ArrowRight")
    page.wait_for_function(
        "old => JSON.stringify(window.__vizmoTest({bodies: [3]}).bodyPositions[0]) !== old",
        arg=json.dumps(before[2]),
    )
    after = scene_report(page, bodies=links)["bodyPositions"]
    assert after[0] == pytest.approx(before[0])  # the link before the joint stays
    assert after[2] != pytest.approx(before[2])  # the last link swings


def test_a_saved_edit_is_in_the_file_vizmo_info_reads(
    context: BrowserContext, server: Served, api: ApiClient, workspace: str, tmp_path: Path
) -> None:
    page = _page(context)
    open_scene(page, server, workspace, env="narrow.env", map="narrow.map")
    add_node_at(page, 3.0)
    page.get_by_role("button", name="Save (1)").click()
    page.get_by_role("menuitem", name="Save narrow.map 1 edit").click()
    page.get_by_role("button", name="Save", exact=True).wait_for()
    for name in ("narrow.env", "narrow.map", "robot.g", "plate.g"):
        (tmp_path / name).write_bytes(
            api.client.get(f"/workspaces/{workspace}/files/{name}").content
        )
    shown = subprocess.run(
        [str(VIZMO), "info", str(tmp_path / "narrow.map")],
        capture_output=True,
        text=True,
        check=True,
    )
    assert json.loads(shown.stdout)["nodes"] == 3


def test_two_people_see_each_others_edits_within_a_second(
    browser: Browser, context: BrowserContext, server: Served, workspace: str
) -> None:
    mine = _page(context)
    open_scene(mine, server, workspace, env="narrow.env", map="narrow.map")
    others = _context(browser, server, *SECOND)
    theirs = _page(others)
    open_scene(theirs, server, workspace, env="narrow.env", map="narrow.map")
    # Each sees who is here.
    mine.locator("[data-testid=present] [data-user=bob]").wait_for()
    theirs.locator("[data-testid=present] [data-user=admin]").wait_for()
    add_node_at(mine, 3.0)
    wait_report(theirs, "r.roadmapNodes === 3", timeout=1_000)
    # Bob has nothing of his own to undo; his undo leaves admin's node.
    assert theirs.get_by_role("button", name="Undo", exact=True).is_disabled()
    others.close()


def test_a_stale_save_opens_the_conflict_dialog_and_saves_as_a_new_file(
    context: BrowserContext, server: Served, api: ApiClient, workspace: str
) -> None:
    page = _page(context)
    open_scene(page, server, workspace, env="narrow.env", map="narrow.map")
    add_node_at(page, 3.0)
    original = api.client.get(f"/workspaces/{workspace}/files/narrow.map").content
    put = api.client.put(
        f"/workspaces/{workspace}/files/narrow.map",
        content=original + b"# saved by someone else\n",
        headers={"If-Match": '"1"'},
    )
    assert put.status_code == 200, put.text
    page.get_by_role("button", name="Save (1)").click()
    page.get_by_role("menuitem", name="Save narrow.map 1 edit").click()
    dialog = page.locator("[data-testid=conflict-dialog]")
    dialog.wait_for()
    dialog.get_by_role("button", name="Save the edits as a new file").click()
    page.locator("[data-testid=save-as]").get_by_role("button", name="Save").click()
    page.locator("[data-testid=save-as]").wait_for(state="detached")
    saved = api.client.get(f"/workspaces/{workspace}/files/narrow-edited.map")
    assert saved.status_code == 200
    assert saved.text.count("\n") > original.count(b"\n")


def test_a_face_of_the_bounding_box_is_dragged_by_its_handle(
    context: BrowserContext, server: Served, api: ApiClient, workspace: str
) -> None:
    page = _page(context)
    open_scene(page, server, workspace, env="narrow.env")
    page.get_by_text("Scene", exact=True).first.click()
    page.get_by_text("x+", exact=True).click()
    report = wait_report(page, "r.gizmoAt !== null")
    (x, y), (dx, dy) = report["gizmoAt"], report["gizmoDirections"][0]
    # Grab the x arrow halfway along it and pull it outwards.
    drag(
        page,
        [x + 50 * dx, y + 50 * dy],
        [(50 * dx + 10 * k * dx, 50 * dy + 10 * k * dy) for k in range(1, 8)],
    )
    page.mouse.up()
    page.get_by_role("button", name="Save (1)").wait_for()
    ranges = api.scene(workspace, env="narrow.env")["document"]["boundary"]["ranges"]
    assert ranges[0][0] == -8 and ranges[0][1] > 8.5 and ranges[1] == [-4, 4]


def test_a_scaled_obstacle_gets_a_scaled_mesh_and_meets_the_robot(
    context: BrowserContext, server: Served, api: ApiClient, workspace: str
) -> None:
    page = _page(context)
    assert open_scene(page, server, workspace, env="narrow.env")["colliding"] == 0
    page.get_by_text("Obstacle 1", exact=True).click()
    field = page.get_by_label("scale y", exact=True)
    field.fill("3")
    field.press("Tab")
    page.get_by_role("button", name="Scale", exact=True).click()
    page.get_by_role("button", name="Save (1)").wait_for()
    # The plate below the robot, three times as thick, reaches into the slot.
    wait_report(page, "r.colliding === 2")
    files = {f["path"] for f in api.client.get(f"/workspaces/{workspace}/files").json()}
    assert "plate-x1-3-1.g" in files
    document = api.scene(workspace, env="narrow.env")["document"]
    assert document["bodies"][1]["mesh"] == "plate-x1-3-1.g"


def go_to_frame(page: Page, frame: int) -> None:
    """The timeline at frame ``frame`` (0-based; the field counts from 1)."""
    field = page.get_by_label("Go to frame")
    field.fill(str(frame + 1))
    field.press("Enter")
    page.wait_for_function(f"() => window.__vizmoTest().frame === {frame}")


def test_a_moving_obstacle_plays_its_own_path_and_is_moved_at_a_frame(
    context: BrowserContext, server: Served, api: ApiClient, tmp_path: Path
) -> None:
    workspace = api.create(f"editing-{next(_names)}", crossing_files())
    page = _page(context)
    door = 3  # the robot's body, the two walls', then the door's
    report = open_scene(page, server, workspace, env="crossing.env", path="crossing.path")
    assert report["pathFrames"] == 100
    # The door closes on the robot in the middle of the path: those frames are red.
    wait_report(page, "r.collidingFrames > 0")
    at_start = scene_report(page, bodies=[door])["bodyPositions"][0]
    go_to_frame(page, 25)
    assert scene_report(page, bodies=[door])["bodyPositions"][0] != pytest.approx(at_start)

    page.get_by_text("Moving obstacle 3", exact=True).click()
    summary = page.locator("[data-testid=obstacle-motion-summary]")
    summary.get_by_text("100 frames", exact=False).wait_for()
    page.get_by_role("button", name="Clear its path").click()
    wait_report(page, "r.collidingFrames === 0")  # at rest the door stands open
    summary.get_by_text("None yet", exact=False).wait_for()

    # Closed at frame 51 (index 50): it slides down from its rest pose and stays, in the
    # robot's way.
    go_to_frame(page, 50)
    set_dof(page, "y", 0.0)
    wait_report(page, "r.collidingFrames > 0")
    summary.get_by_text("51 frames, keys at frames 1, 51", exact=False).wait_for()
    assert scene_report(page, bodies=[door])["bodyPositions"][0][1] == pytest.approx(0.0, abs=1e-6)
    page.locator("canvas[data-vizmo=view]").focus()
    page.keyboard.press("Control+z")
    wait_report(page, "r.collidingFrames === 0")
    page.keyboard.press("Control+Shift+z")
    wait_report(page, "r.collidingFrames > 0")

    page.get_by_role("button", name="Save (4)").click()  # clear, key, undo, redo
    page.get_by_role("menuitem", name="Save crossing.path 4 edits").click()
    page.get_by_role("button", name="Save", exact=True).wait_for()
    for name in ("crossing.env", "crossing.path", "robot.g", "wall.g", "door.g"):
        (tmp_path / name).write_bytes(
            api.client.get(f"/workspaces/{workspace}/files/{name}").content
        )
    assert "#VIZMO_OBSTACLE 2 51" in (tmp_path / "crossing.path").read_text()
    checked = subprocess.run(
        [
            str(VIZMO),
            "check",
            str(tmp_path / "crossing.env"),
            "--path",
            str(tmp_path / "crossing.path"),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    # The robot's box meets the door's in x on frames 44-55, where the door is down by then.
    assert json.loads(checked.stdout)["invalid"] == 12


def test_an_obstacle_made_moving_gets_a_path_of_its_own(
    context: BrowserContext, server: Served, api: ApiClient
) -> None:
    workspace = api.create(f"editing-{next(_names)}", crossing_files())
    page = _page(context)
    opened = {"env": "crossing.env", "path": "crossing.path"}
    open_scene(page, server, workspace, **opened)
    page.get_by_text("Obstacle 1", exact=True).click()
    page.get_by_label("moving", exact=True).click(force=True)  # checked once the edit is in
    page.get_by_text("Moving obstacle 1", exact=True).wait_for()
    summary = page.locator("[data-testid=obstacle-motion-summary]")
    summary.get_by_text("None yet", exact=False).wait_for()
    go_to_frame(page, 10)
    set_dof(page, "rz", 45)  # a 2D scene: the wall turns about z
    summary.get_by_text("11 frames, keys at frames 1, 11", exact=False).wait_for()
    document = api.client.get(f"/workspaces/{workspace}/scene", params=opened).json()["document"]
    assert document["path"]["obstacles"] == [0, 2]
    wall = document["multibodies"][1]
    assert wall["moving"] and [d["name"] for d in wall["dofs"]] == ["x", "y", "rz"]
