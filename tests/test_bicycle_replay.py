"""Replay of a bicycle run: the rolling-run scene, ``wip-pin replay --html`` and the page in headless chromium."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers.browser import open_page, screenshot

from wip_pin.bicycle import WhippleParameters, load_whipple
from wip_pin.bicycle.simulate import simulate_whipple
from wip_pin.cli import main
from wip_pin.viewer.rolling_scene import RollingReplayScene, load_rolling_run
from wip_pin.viewer.run_kind import is_rolling_run

DURATION = 1.0  # [s]
#: The scene's node poses against Pinocchio's placements of the run's own q at the run's times (no
#: interpolation needed at those instants): rounding [m].
POSE_TOLERANCE = 1e-12
#: A pixel belongs to the bicycle when a channel differs by more than this from the frame with it hidden [0-255].
PIXEL_THRESHOLD = 40
#: Fewest bicycle pixels in the 800 x 450 viewport for "visible" (the bicycle covers ~1 %) [px].
MIN_BICYCLE_PIXELS = 300
#: The animation stores single-precision floats (2^-24 relative, positions of a few metres) [m].
PAGE_POSE_TOLERANCE = 1e-5


@pytest.fixture(scope="module")
def bike_run(tmp_path_factory):
    directory = tmp_path_factory.mktemp("bicycle_replay")
    run = simulate_whipple(load_whipple(WhippleParameters.benchmark()), 5.0, roll_rate0=0.3, duration=DURATION)
    path = directory / "run.npz"
    run.save(path)
    return run, path


def test_a_bicycle_run_is_a_rolling_run(bike_run):
    run, path = bike_run
    assert is_rolling_run(path)
    loaded = load_rolling_run(path)
    assert loaded.root == "free-flyer" and loaded.urdf == load_whipple().urdf
    np.testing.assert_array_equal(loaded.q, run.q)


def test_scene_poses_are_pinocchios_placements(bike_run):
    run, path = bike_run
    scene = RollingReplayScene(load_rolling_run(path), fps=100.0)  # frames at the run's own 0.01 s samples
    assert len(scene.times) == len(run.t)
    model, visuals = scene.model, scene.visual_model
    data, visual_data = model.createData(), visuals.createData()
    for k in (0, len(run.t) // 2, len(run.t) - 1):
        pin.forwardKinematics(model, data, run.q[k])
        pin.updateGeometryPlacements(model, data, visuals, visual_data)
        for i, track in enumerate(scene.tracks):
            np.testing.assert_allclose(track.matrix(k)[:3, 3], visual_data.oMg[i].translation, atol=POSE_TOLERANCE)
    # A small lean: the rear hub stays close to r_R = 0.3 m above the ground all along.
    wheel = next(i for i, g in enumerate(visuals.geometryObjects) if g.name.startswith("rear_wheel"))
    assert np.all(scene.tracks[wheel].position[:, 2] > 0.29)


@pytest.mark.browser
def test_html_replay_loads_from_file_and_shows_the_bicycle(bike_run, browser, tmp_path, capsys):
    run, path = bike_run
    html = tmp_path / "bike.html"
    assert main(["replay", str(path), "--html", str(html)]) == 0
    assert "wrote" in capsys.readouterr().err
    requests: list[str] = []
    page = open_page(browser, html.as_uri(), requests)
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    assert page.evaluate("viewer.animator.duration") == pytest.approx(DURATION)
    page.evaluate("viewer.animator.play(); viewer.animator.pause(); viewer.animator.seek(0.5)")
    shown = screenshot(page).astype(int)
    page.evaluate("viewer.set_property(['meshcat', 'pinocchio'], 'visible', false); viewer.set_dirty()")
    hidden = screenshot(page).astype(int)
    mask = np.max(np.abs(shown - hidden), axis=2) > PIXEL_THRESHOLD
    assert mask.sum() >= MIN_BICYCLE_PIXELS
    # The rear wheel's node at t = 0.5 s is where Pinocchio puts it for the run's q at 0.5 s.
    model = pin.buildModelFromXML(run.urdf, pin.JointModelFreeFlyer())
    data = model.createData()
    pin.forwardKinematics(model, data, run.q[50])
    node = page.evaluate(
        """() => { const o = viewer.scene_tree.find(['meshcat', 'pinocchio', 'visuals', 'rear_wheel_0']).object;
        return Array.from(o.matrix.elements); }"""
    )
    matrix = np.array(node).reshape(4, 4).T
    np.testing.assert_allclose(
        matrix[:3, 3], data.oMi[model.getJointId("rear_wheel_joint")].translation, atol=PAGE_POSE_TOLERANCE
    )
    assert requests == [html.as_uri()]
    assert errors == []
    page.context.close()


def test_replay_refuses_a_robot_option_for_a_rolling_run(bike_run, capsys):
    _, path = bike_run
    assert main(["replay", str(path), "--html", "/tmp/never.html", "--params", "x.toml"]) == 2
    assert "rolling run file holds its URDF" in capsys.readouterr().err


@pytest.mark.browser
def test_live_replay_serves_the_bicycle_on_loopback_and_stops(bike_run, browser, replay_command):
    from helpers.viewer_processes import EXIT_TIMEOUT, check_loopback_only, is_gone, url_port, wait_until

    _, path = bike_run
    command = replay_command(str(path), "--no-open", "--wait", "30")
    url = command.wait_for_line("meshcat viewer: ").split(": ", 1)[1]
    pid = command.server_pid()
    check_loopback_only(pid, url_port(url))
    page = open_page(browser, url)
    page.wait_for_function(
        "viewer.scene_tree.find(['meshcat', 'pinocchio', 'visuals', 'rear_wheel_0']).object.children.length > 0",
        timeout=30_000,
    )
    shown = screenshot(page).astype(int)
    page.evaluate("viewer.set_property(['meshcat', 'pinocchio'], 'visible', false); viewer.set_dirty()")
    hidden = screenshot(page).astype(int)
    assert (np.max(np.abs(shown - hidden), axis=2) > PIXEL_THRESHOLD).sum() >= MIN_BICYCLE_PIXELS
    page.context.close()
    code, stderr = command.finish()
    assert code == 0, stderr
    assert wait_until(lambda: is_gone(pid), EXIT_TIMEOUT)
