"""The replay in a real browser: Debian's headless chromium driven by playwright.

What a person would check by eye, checked from screenshots and from the
page's own three.js scene:

* the standalone HTML file loads from file:// and requests nothing else;
* its controls play, pause and seek the animation;
* the robot is visible (a frame differs from the same frame with the robot hidden);
* the robot is where the trajectory puts it at t = 0, T/2 and T (its nodes'
  transforms against the closed-form motion, its pixels displaced in the
  direction of travel, and where the page's camera projects it);
* the live viewer's page renders the same robot, and its server listens on
  loopback only and is gone after SIGTERM.

The motion is written down in closed form (tests/test_viewer_trajectories.py),
never simulated. These tests fail, not skip, without chromium.
"""

from __future__ import annotations

import math
import re
import signal

import numpy as np
import pinocchio as pin
import pytest
from helpers.browser import PAGE_TIMEOUT, open_page, screenshot
from helpers.viewer_motions import rolling_pose, rolling_trajectory
from helpers.viewer_processes import EXIT_TIMEOUT, ReplayCommand, check_loopback_only, is_gone, url_port, wait_until

from wip_pin.simulation.trajectory import save_trajectory
from wip_pin.viewer import build_visual_model, export_html

pytestmark = pytest.mark.browser

#: The test motion: straight ahead at SPEED [m/s] for DURATION [s], heading
#: HEADING and pitch ALPHA [rad] (any heading: the camera turns with the motion).
SPEED, DURATION, HEADING, ALPHA = 0.5, 2.0, 0.6, 0.15
#: A pixel belongs to the robot when a colour channel differs by more than
#: this from the same frame with the robot hidden [0-255] (SwiftShader's
#: antialiasing moves edges by a few levels).
PIXEL_THRESHOLD = 40
#: Fewest robot pixels for "the robot is visible" [px] (it covers about
#: 2-4 % of the 800 x 450 viewport; a robot off-screen or hidden gives 0).
MIN_ROBOT_PIXELS = 2000
#: Pose agreement between the page's transforms and the closed form: the
#: animation stores single-precision floats (2^-24 relative) [m] / [-].
PAGE_POSE_TOLERANCE = 1e-5
#: Fewest pixels the robot's centroid moves across the screen between t = 0
#: and t = T (the camera frames the whole 1 m run in an 800 px viewport,
#: the robot goes from one side to the other: about half the width) [px].
MIN_SCREEN_TRAVEL = 200
#: Largest distance between where the page's camera projects the body's
#: centre and the robot's pixels [px] (the body is tens of pixels wide).
PROJECTION_TOLERANCE = 8
#: Smallest overlap (intersection over union) of the robot's pixels in the
#: live page and in the file, at the same pose and camera [-]: the same
#: scene, apart from antialiased edges.
MIN_SAME_ROBOT_OVERLAP = 0.9
#: Largest mean difference between the live page and the file at the same
#: frame, over all pixels and channels [0-255 levels]: the same scene and
#: camera render alike (measured: 0); a missing marker or another camera
#: gives several levels.
SAME_PAGE_PIXEL_TOLERANCE = 1.0


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    """(robot, trajectory, .npz path, .html path) of the test motion."""
    directory = tmp_path_factory.mktemp("browser")
    wip, trajectory = rolling_trajectory(speed=SPEED, duration=DURATION, heading=HEADING, alpha=ALPHA, rate=50.0)
    save_trajectory(trajectory, directory / "run.npz")
    export_html(trajectory, directory / "run.html", fps=30.0)
    return wip, trajectory, directory / "run.npz", directory / "run.html"


@pytest.fixture
def html_page(browser, replay):
    requests: list[str] = []
    page = open_page(browser, replay[3].as_uri(), requests)
    page.evaluate("document.getElementById('wip-caption').style.display = 'none'")
    page.evaluate("document.getElementById('wip-hud').style.display = 'none'")  # the live page has none
    page.evaluate("viewer.animator.pause()")
    yield page, requests
    page.context.close()


def seek(page, t: float) -> None:
    page.evaluate(f"viewer.animator.play(); viewer.animator.pause(); viewer.animator.seek({t!r})")


def set_robot_visible(page, visible: bool) -> None:
    page.evaluate(
        f"viewer.set_property(['meshcat', 'pinocchio'], 'visible', {str(visible).lower()}); viewer.set_dirty()"
    )


def robot_mask(page) -> np.ndarray:
    """Pixels that change when the robot is hidden (H, W) bool."""
    shown = screenshot(page).astype(int)
    set_robot_visible(page, False)
    hidden = screenshot(page).astype(int)
    set_robot_visible(page, True)
    return np.max(np.abs(shown - hidden), axis=2) > PIXEL_THRESHOLD


def node_matrix(page, path: list[str], world: bool = False) -> np.ndarray:
    """A node's transform in its parent's frame (or three.js world), as a 4x4 array."""
    attribute = "matrixWorld" if world else "matrix"
    elements = page.evaluate(
        f"""() => {{ const o = viewer.scene_tree.find({path!r}).object; o.updateMatrixWorld(true);
        return Array.from(o.{attribute}.elements); }}"""
    )
    return np.array(elements).reshape(4, 4).T  # three.js stores column-major


def project_to_screen(page, path: list[str]) -> np.ndarray:
    """Where the page's camera puts a node's origin on screen [px]."""
    x, y = page.evaluate(
        f"""() => {{ const o = viewer.scene_tree.find({path!r}).object; o.updateMatrixWorld(true);
        const p = new MeshCat.THREE.Vector3().setFromMatrixPosition(o.matrixWorld).project(viewer.camera);
        const c = viewer.renderer.domElement;
        return [(p.x + 1) / 2 * c.clientWidth, (1 - p.y) / 2 * c.clientHeight]; }}"""
    )
    return np.array([x, y])


def left_wheel_centre(wip, x: float, y: float, theta: float) -> list[float]:
    """World position of the left wheel's centre, d/2 left of the axle midpoint (x, y) at height r."""
    half = wip.track_width / 2
    return [x - half * math.sin(theta), y + half * math.cos(theta), wip.wheel_radius]


def describe_robot(page) -> list:
    """Every robot node: name, geometry (type, sizes in single precision as the file holds them), colour."""
    return page.evaluate(
        """() => { const out = [];
        const size = p => Object.keys(p).sort().map(k => [k, typeof p[k] === "number" ? Math.fround(p[k]) : p[k]]);
        viewer.scene_tree.find(['meshcat', 'pinocchio', 'visuals']).object.traverse(o => {
            if (o.isMesh) {
                out.push([o.parent.name, o.geometry.type, size(o.geometry.parameters || {}),
                          o.material.color.getHexString()]); } });
        return out.sort(); }"""
    )


def test_html_plays_from_file_with_no_other_request_and_its_controls_work(html_page, replay):
    page, requests = html_page
    errors = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    folder = "viewer.animator.folder.__folders['default']"
    assert page.evaluate(f"{folder}.__controllers.map(c => c.property)")[:4] == ["play", "pause", "reset", "time"]
    assert page.evaluate("viewer.animator.duration") == pytest.approx(DURATION)
    page.click(".dg.main .close-button")  # "Open Controls"
    # a tenth of real time: the pause below lands inside the run even when the machine is loaded (at real time
    # a full test run once clicked it after the end)
    page.evaluate("viewer.animator.mixer.timeScale = 0.1")
    page.click('.dg li.function >> text="play"')
    assert page.evaluate("viewer.animator.playing") is True
    page.wait_for_timeout(300)
    page.click('.dg li.function >> text="pause"')
    assert page.evaluate("viewer.animator.playing") is False
    assert 0.0 < page.evaluate("viewer.animator.time") < DURATION
    page.evaluate(f"{folder}.__controllers.find(c => c.property === 'time').setValue(1.0)")  # the seek slider
    x, y, theta, _, _ = rolling_pose(replay[0], 1.0, SPEED, 0.0, HEADING)
    body = node_matrix(page, ["meshcat", "pinocchio", "visuals", "body_0"])
    assert body[0, 3] == pytest.approx(
        x + replay[0].params.com_distance * math.sin(ALPHA) * math.cos(theta), abs=PAGE_POSE_TOLERANCE
    )
    screenshot(page)
    assert requests == [replay[3].as_uri()]
    assert errors == []


def test_missing_chromium_fails_with_the_install_hint(monkeypatch, tmp_path):
    from helpers import browser as browser_module

    monkeypatch.setattr(browser_module, "CHROMIUM", tmp_path / "chromium")
    with pytest.raises(pytest.fail.Exception, match="apt-get install -y chromium"):
        browser_module.require_chromium()


def test_robot_is_visible(html_page):
    page, _ = html_page
    seek(page, 0.0)
    mask = robot_mask(page)
    assert mask.sum() >= MIN_ROBOT_PIXELS
    rows, columns = np.nonzero(mask)
    height, width = mask.shape
    assert 0 < columns.min() and columns.max() < width - 1 and 0 < rows.min() and rows.max() < height - 1  # in frame


def test_robot_is_where_the_trajectory_puts_it(html_page, replay):
    page, _ = html_page
    wip, params = replay[0], replay[0].params
    offset = node_matrix(page, ["meshcat"])
    centroids = []
    for t in (0.0, DURATION / 2, DURATION):
        seek(page, t)
        x, y, theta, phi_left, _ = rolling_pose(wip, t, SPEED, 0.0, HEADING)
        body = node_matrix(page, ["meshcat", "pinocchio", "visuals", "body_0"])
        lean = params.com_distance * math.sin(ALPHA)
        centre = [
            x + lean * math.cos(theta),
            y + lean * math.sin(theta),
            params.wheel_radius + params.com_distance * math.cos(ALPHA),
        ]
        np.testing.assert_allclose(body[:3, 3], centre, atol=PAGE_POSE_TOLERANCE)
        np.testing.assert_allclose(
            body[:3, :3], pin.utils.rotate("z", theta) @ pin.utils.rotate("y", ALPHA), atol=PAGE_POSE_TOLERANCE
        )
        wheel = node_matrix(page, ["meshcat", "pinocchio", "visuals", "left_wheel_1"])  # the spoke shows the spin
        spin = pin.utils.rotate("z", theta) @ pin.utils.rotate("y", ALPHA + phi_left)
        np.testing.assert_allclose(wheel[:3, :3], spin, atol=PAGE_POSE_TOLERANCE)
        mask = robot_mask(page)
        rows, columns = np.nonzero(mask)
        centroids.append(np.array([columns.mean(), rows.mean()]))
        projected = project_to_screen(page, ["meshcat", "pinocchio", "visuals", "body_0"])
        distance = np.min(np.hypot(columns - projected[0], rows - projected[1]))
        assert distance <= PROJECTION_TOLERANCE
    # The camera orbits the origin: the scene is shifted to put the motion's middle there.
    middle = np.array([SPEED * DURATION / 2 * math.cos(HEADING), SPEED * DURATION / 2 * math.sin(HEADING)])
    assert np.linalg.norm(middle + offset[:2, 3]) <= wip.wheel_radius + params.com_distance
    # Seen from the right of the direction of travel: the robot runs left to right.
    assert centroids[2][0] - centroids[0][0] >= MIN_SCREEN_TRAVEL
    assert centroids[0][0] < centroids[1][0] < centroids[2][0]


def test_live_page_renders_the_same_robot_and_its_server_stops(browser, replay, html_page):
    html, _ = html_page
    command = ReplayCommand(str(replay[2]), "--no-open", "--wait", "60", "--speed", "4", "--keep")
    try:
        url = command.wait_for_line("meshcat viewer: ").split()[-1]
        live = open_page(browser, url)
        command.wait_for_line("serving ")
        # the live page has the caption and the display too, at the last frame once the playback is over
        hud = "document.getElementById('wip-hud') && document.getElementById('wip-hud').textContent"
        live.wait_for_function(f"({hud} || '').startsWith('t {DURATION:.2f} s')", timeout=PAGE_TIMEOUT)
        caption = live.evaluate("document.getElementById('wip-caption').textContent")
        assert caption.startswith("WIP replay") and f"{DURATION:.2f} s" in caption
        live.add_style_tag(content="#wip-hud, #wip-caption { display: none !important; }")  # as on html_page
        pid = command.server_pid()
        check_loopback_only(pid, url_port(url))
        robot = describe_robot(live)
        assert robot == describe_robot(html) and len(robot) == build_visual_model(replay[0]).ngeoms
        seek(html, DURATION)  # the live page ends on the last frame
        difference = np.abs(screenshot(live).astype(int) - screenshot(html).astype(int)).mean()
        assert difference <= SAME_PAGE_PIXEL_TOLERANCE
        live_mask, html_mask = robot_mask(live), robot_mask(html)
        overlap = np.sum(live_mask & html_mask) / np.sum(live_mask | html_mask)
        assert live_mask.sum() >= MIN_ROBOT_PIXELS and overlap >= MIN_SAME_ROBOT_OVERLAP
        live.context.close()
        # A page opened after the playback gets the final pose, then the animation controls.
        late = open_page(browser, url)
        final = rolling_pose(replay[0], DURATION, SPEED, 0.0, HEADING)
        wheel = ["meshcat", "pinocchio", "visuals", "left_wheel_0"]
        np.testing.assert_allclose(
            node_matrix(late, wheel)[:3, 3], left_wheel_centre(replay[0], *final[:3]), atol=PAGE_POSE_TOLERANCE
        )
        seek(late, 0.0)
        np.testing.assert_allclose(
            node_matrix(late, wheel)[:3, 3], left_wheel_centre(replay[0], 0.0, 0.0, HEADING), atol=PAGE_POSE_TOLERANCE
        )
        late.context.close()
        command.process.send_signal(signal.SIGTERM)
        code, _ = command.finish()
        assert code == 143
        assert wait_until(lambda: is_gone(pid), EXIT_TIMEOUT)
    finally:
        command.close()


#: Agreement of the arrow's rendered geometry with where its base and tip must be [m]: the animation
#: stores single-precision floats, and a cone's tip is a vertex (no tessellation error along the axis).
ARROW_GEOMETRY_TOLERANCE = 1e-5


def world_vertices(page, path: list[str]) -> np.ndarray:
    """Every vertex of the meshes under a node, in three.js world coordinates, as the renderer places them."""
    return np.array(
        page.evaluate(
            f"""() => {{ const root = viewer.scene_tree.find({path!r}).object; root.updateMatrixWorld(true);
            const out = [];
            root.traverse(o => {{ if (!o.isMesh) return;
                const p = o.geometry.attributes.position, v = new MeshCat.THREE.Vector3();
                for (let i = 0; i < p.count; i++) {{
                    v.fromBufferAttribute(p, i).applyMatrix4(o.matrixWorld); out.push([v.x, v.y, v.z]); }} }});
            return out; }}"""
        )
    )


def test_velocity_arrow_starts_at_its_point_and_ends_at_its_tip(html_page, replay):
    """The axle's arrow: the shaft from the axle midpoint forward, the head on the shaft, the tip at v * T_arrow."""
    from wip_pin.viewer.options import SceneOptions
    from wip_pin.viewer.scene import ARROW_HEAD_LENGTH, AXLE_VELOCITY

    page, _ = html_page
    wip = replay[0]
    arrow_time = SceneOptions().velocity_arrow_time
    seek(page, DURATION / 2)
    x, y, theta, _, _ = rolling_pose(wip, DURATION / 2, SPEED, 0.0, HEADING)
    # the scene's offset (the camera orbits the motion's middle) and three.js's y-up world
    world = node_matrix(page, ["meshcat"], world=True)
    base = world[:3, :3] @ np.array([x, y, 0.0]) + world[:3, 3]
    direction = world[:3, :3] @ np.array([math.cos(theta), math.sin(theta), 0.0])
    length = SPEED * arrow_time
    parts = {}
    for part in ("shaft", "head"):
        vertices = world_vertices(page, ["meshcat", *AXLE_VELOCITY.split("/"), part])
        along = (vertices - base) @ direction
        parts[part] = (along.min(), along.max())
    shaft_start, shaft_end = parts["shaft"]
    head_start, tip = parts["head"]
    assert shaft_start == pytest.approx(0.0, abs=ARROW_GEOMETRY_TOLERANCE)  # the shaft starts at its point
    assert tip == pytest.approx(length, abs=ARROW_GEOMETRY_TOLERANCE)  # the tip is where the point will be
    assert shaft_end == pytest.approx(head_start, abs=ARROW_GEOMETRY_TOLERANCE)  # the head sits on the shaft
    head_length = ARROW_HEAD_LENGTH * wip.wheel_radius
    assert tip - head_start == pytest.approx(min(head_length, length), rel=1e-4)


def test_heads_up_display_follows_the_animation(html_page, replay):
    page, _ = html_page
    for t in (0.0, DURATION / 2, DURATION):
        seek(page, t)
        page.evaluate("() => new Promise(resolve => requestAnimationFrame(() => requestAnimationFrame(resolve)))")
        text = page.evaluate("document.getElementById('wip-hud').textContent")
        shown = dict(re.findall(r"(t|α|v) ([+-]?[0-9.]+)", text))
        assert float(shown["t"]) == pytest.approx(t, abs=0.5 / 30)
        assert float(shown["α"]) == pytest.approx(ALPHA, abs=1e-3)
        assert float(shown["v"]) == pytest.approx(SPEED, abs=1e-3)
        assert "N m" in text
