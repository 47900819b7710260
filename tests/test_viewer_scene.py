"""The replay's scene without a browser: frames, poses, markers, camera, animation, HTML file.

Every pose is checked against a closed form of the hand-written motion
(tests/test_viewer_trajectories.py) or against a second computation by the
core, never against numbers the viewer printed.
"""

from __future__ import annotations

import math
import os

import meshcat
import numpy as np
import pinocchio as pin
import pytest
import umsgpack
from helpers.robots import segway_parameters
from helpers.viewer_motions import rolling_pose, rolling_trajectory
from pinocchio.visualize import MeshcatVisualizer

import wip_pin
from wip_pin.engine.constraints import compute_contact_kinematics
from wip_pin.viewer import SceneOptions, build_html, export_html
from wip_pin.viewer.framing import (
    CAMERA_FIELD_OF_VIEW,
    camera_position_property,
    compute_framing,
    compute_travel_direction,
)
from wip_pin.viewer.recording import VIEWER_SCRIPT, RecordingWindow
from wip_pin.viewer.sampling import MAX_FPS, compute_frame_times
from wip_pin.viewer.scene import (
    ARROW_HEAD_LENGTH,
    AXLE_VELOCITY,
    COM_MARKER,
    COM_VELOCITY,
    CONTACTS,
    ROBOT_ROOT,
    ReplayScene,
    robot_node_path,
)
from wip_pin.viewer.tracks import build_animation

#: Pose agreement between the scene's tracks and closed forms [m] / [-]:
#: both are double-precision evaluations of the same rigid motions, apart
#: only by rounding (positions of order 1 m).
POSE_TOLERANCE = 1e-9
#: Agreement with values that went through the file's single-precision
#: floats [-]: 2^-24 relative, times a few for positions of order 1 m.
FLOAT32_TOLERANCE = 1e-6
#: Frame instants are k / fps computed in double precision [s].
TIME_TOLERANCE = 1e-12
#: Speed of the straight test runs [m/s] and their duration [s].
SPEED = 0.5
DURATION = 2.0


@pytest.fixture(params=["default", "segway"])
def robot_params(request):
    return wip_pin.WipParameters.default() if request.param == "default" else segway_parameters()


def expected_body_centre(params, x, y, theta, alpha):
    """World position of the body box's centre (= the body's COM in the generated URDF)."""
    b, r = params.com_distance, params.wheel_radius
    return np.array(
        [x + b * math.sin(alpha) * math.cos(theta), y + b * math.sin(alpha) * math.sin(theta), r + b * math.cos(alpha)]
    )


def test_frame_times_cover_the_run_evenly():
    times = compute_frame_times(2.0, 30.0)
    assert len(times) == 61 and times[0] == 0.0 and times[-1] == 2.0
    np.testing.assert_allclose(np.diff(times), 1.0 / 30.0, atol=TIME_TOLERANCE)
    uneven = compute_frame_times(1.01, 10.0)  # 0, 0.1, ..., 1.0, then the end itself
    assert len(uneven) == 12 and uneven[-1] == 1.01
    assert list(compute_frame_times(0.0, 30.0)) == [0.0]
    for bad in (0.0, -1.0, float("nan"), MAX_FPS * 2, True, "30"):
        with pytest.raises(wip_pin.StateError, match="fps"):
            compute_frame_times(1.0, bad)


def test_robot_nodes_are_pinocchio_meshcat_visualizer_names(default_wip):
    _, trajectory = rolling_trajectory(duration=0.2)
    scene = ReplayScene(default_wip, trajectory, 30.0)
    visualizer = MeshcatVisualizer(default_wip.model, None, scene.visual_model)
    visualizer.initViewer(viewer=meshcat.Visualizer(window=RecordingWindow()))
    visualizer.loadViewerModel(rootNodeName=ROBOT_ROOT)
    for geometry in scene.visual_model.geometryObjects:
        assert robot_node_path(geometry) == visualizer.getViewerNodeName(geometry, pin.GeometryType.VISUAL)
    assert [t.path for t in scene.tracks[: len(scene.visual_model.geometryObjects)]] == [
        robot_node_path(g) for g in scene.visual_model.geometryObjects
    ]


@pytest.mark.parametrize("yaw_rate", [0.0, 0.9])
def test_robot_poses_follow_the_closed_form_motion(robot_params, yaw_rate):
    alpha, heading = 0.2, 0.7
    wip, trajectory = rolling_trajectory(
        robot_params, speed=SPEED, yaw_rate=yaw_rate, heading=heading, alpha=alpha, duration=DURATION, rate=40.0
    )
    scene = ReplayScene(wip, trajectory, fps=25.0)  # frames between the samples: interpolated
    tracks = {t.path: t for t in scene.tracks}
    body, left = tracks[f"{ROBOT_ROOT}/visuals/body_0"], tracks[f"{ROBOT_ROOT}/visuals/left_wheel_0"]
    d, r = robot_params.track_width, robot_params.wheel_radius
    for k, t in enumerate(scene.times):
        x, y, theta, _, _ = rolling_pose(wip, float(t), SPEED, yaw_rate, heading)
        np.testing.assert_allclose(
            body.position[k], expected_body_centre(robot_params, x, y, theta, alpha), atol=POSE_TOLERANCE
        )
        lateral = np.array([-math.sin(theta), math.cos(theta), 0.0])
        np.testing.assert_allclose(left.position[k], np.array([x, y, r]) + d / 2 * lateral, atol=POSE_TOLERANCE)
        R = body.matrix(k)[:3, :3]
        expected_R = pin.utils.rotate("z", theta) @ pin.utils.rotate("y", alpha)
        np.testing.assert_allclose(R, expected_R, atol=POSE_TOLERANCE)


def test_contact_points_match_the_core_contact_kinematics(robot_params):
    wip, trajectory = rolling_trajectory(robot_params, yaw_rate=0.5, heading=-0.3, alpha=-0.1, duration=1.0, rate=30.0)
    scene = ReplayScene(wip, trajectory, fps=30.0)
    for k, q in enumerate(scene.q):
        core = compute_contact_kinematics(wip, q).points
        np.testing.assert_allclose(scene.contact_points[:, k], core, atol=POSE_TOLERANCE)
        assert np.all(np.abs(core[:, 2]) <= POSE_TOLERANCE)  # on the ground
    lift = {t.path: t for t in scene.tracks}[CONTACTS[0]].position[:, 2]
    assert np.all(lift > 0)  # the markers sit just above the ground


def test_centre_of_mass_and_velocity_arrows(robot_params):
    alpha, heading, arrow_time = 0.25, 0.4, 0.5
    wip, trajectory = rolling_trajectory(robot_params, speed=SPEED, heading=heading, alpha=alpha, duration=1.0)
    scene = ReplayScene(wip, trajectory, fps=10.0, options=SceneOptions(velocity_arrow_time=arrow_time))
    tracks = {t.path: t for t in scene.tracks}
    p = robot_params
    total = p.body_mass + 2 * p.wheel_mass
    direction = np.array([math.cos(heading), math.sin(heading), 0.0])
    for k, t in enumerate(scene.times):
        x, y = SPEED * t * direction[:2]
        com = np.array([x, y, p.wheel_radius]) + p.body_mass * p.com_distance / total * np.array(
            [math.sin(alpha) * direction[0], math.sin(alpha) * direction[1], math.cos(alpha)]
        )
        np.testing.assert_allclose(tracks[COM_MARKER].position[k], com, atol=POSE_TOLERANCE)
        for path in (AXLE_VELOCITY, COM_VELOCITY):  # both points move at v along the heading
            pointing = tracks[path].matrix(k)[:3, 1]  # arrows lie along their group's y axis
            np.testing.assert_allclose(pointing, direction, atol=POSE_TOLERANCE)
            shaft = tracks[f"{path}/shaft"].scale[k, 1]
            head_start = tracks[f"{path}/head"].position[k, 1]
            head = tracks[f"{path}/head"].scale[k, 0] * ARROW_HEAD_LENGTH * wip.wheel_radius
            assert head_start == pytest.approx(shaft, abs=POSE_TOLERANCE)
            assert shaft + head == pytest.approx(SPEED * arrow_time, abs=POSE_TOLERANCE)


def test_options_leave_out_markers(default_wip):
    _, trajectory = rolling_trajectory(duration=0.5)
    scene = ReplayScene(default_wip, trajectory, 10.0, SceneOptions(com=False, velocity=False, contacts=False))
    assert all(t.path.startswith(ROBOT_ROOT) for t in scene.tracks)
    with pytest.raises(wip_pin.StateError, match="velocity_arrow_time"):
        SceneOptions(velocity_arrow_time=0.0)


def test_travel_direction_and_camera_side():
    along = compute_travel_direction(np.column_stack([np.linspace(3, -1, 20), np.zeros(20)]), 0.0, 1.0)
    np.testing.assert_allclose(along, [-1, 0, 0], atol=POSE_TOLERANCE)  # oriented from start to end
    still = compute_travel_direction(np.zeros((5, 2)), math.pi / 2, 1.0)
    np.testing.assert_allclose(still, [0, 1, 0], atol=POSE_TOLERANCE)  # the heading when not moving
    framing = compute_framing(
        np.array([0, -0.2, 0]), np.array([4, 0.2, 0.6]), np.column_stack([np.linspace(0, 4, 9), np.zeros(9)]), 0.0
    )
    assert framing.camera_position[1] < 0  # on the right of +x travel: +x runs left to right on screen
    np.testing.assert_allclose(framing.offset, [-2, 0, -0.3], atol=POSE_TOLERANCE)


def test_camera_sees_every_corner_of_the_motion():
    """Project the bounding box's corners with a pinhole camera looking at the origin."""
    lower, upper = np.array([-1.0, -3.0, 0.0]), np.array([2.0, 5.0, 0.8])
    path = np.column_stack([np.linspace(-1, 2, 10), np.linspace(-3, 5, 10)])
    framing = compute_framing(lower, upper, path, 0.0, aspect=16 / 9)
    eye = framing.camera_position
    forward = -eye / np.linalg.norm(eye)
    right = np.cross(forward, [0, 0, 1])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    tan_v = math.tan(CAMERA_FIELD_OF_VIEW / 2)
    for corner in np.array(np.meshgrid(*zip(lower, upper, strict=True))).reshape(3, -1).T:
        relative = corner + framing.offset - eye
        depth = relative @ forward
        assert depth > 0
        assert abs(relative @ up) / depth <= tan_v
        assert abs(relative @ right) / depth <= tan_v * 16 / 9


def test_camera_property_is_the_world_position_in_the_rotated_frame():
    """meshcat's camera lives in a node turned +90 deg about x: R_x(90) property = world position."""
    world = np.array([1.0, -2.0, 3.0])
    np.testing.assert_allclose(
        pin.utils.rotate("x", math.pi / 2) @ camera_position_property(world), world, atol=POSE_TOLERANCE
    )


def test_animation_holds_the_tracks_in_single_precision(default_wip):
    _, trajectory = rolling_trajectory(duration=1.0)
    scene = ReplayScene(default_wip, trajectory, 20.0)
    lowered = build_animation(scene.tracks, scene.times, scene.fps).lower()
    by_path = {entry["path"]: entry["clip"] for entry in lowered}
    body = next(t for t in scene.tracks if t.path.endswith("body_0"))
    clip = by_path[f"/meshcat/{body.path}"]
    assert clip["fps"] == scene.fps
    tracks = {track["name"]: track for track in clip["tracks"]}
    times = np.frombuffer(tracks[".position"]["times"].data, dtype=np.float32) / scene.fps
    values = np.frombuffer(tracks[".position"]["values"].data, dtype=np.float32).reshape(-1, 3)
    np.testing.assert_allclose(times, scene.times, atol=FLOAT32_TOLERANCE)
    np.testing.assert_allclose(values, body.position, atol=FLOAT32_TOLERANCE)
    quaternions = np.frombuffer(tracks[".quaternion"]["values"].data, dtype=np.float32).reshape(-1, 4)
    assert np.all(np.sum(quaternions[1:] * quaternions[:-1], axis=1) > 0)  # no sign flips between keys


def test_recording_window_keeps_the_scene_like_the_server():
    window = RecordingWindow()
    visualizer = meshcat.Visualizer(window=window)
    visualizer["a/b"].set_object(meshcat.geometry.Box([1, 1, 1]))
    visualizer["a/b"].set_property("visible", False)
    visualizer["a/b"].set_object(meshcat.geometry.Box([2, 2, 2]))  # a new object drops old properties
    visualizer["a/c"].set_transform(np.eye(4))
    visualizer["a/c"].delete()
    commands = [umsgpack.unpackb(c) for c in window.commands()]
    assert [(c["type"], c["path"]) for c in commands] == [("set_object", "/meshcat/a/b")]
    assert commands[0]["object"]["geometries"][0]["width"] == 2


def test_html_file_is_self_contained(tmp_path):
    _, trajectory = rolling_trajectory(duration=1.0)
    path = tmp_path / "run.html"
    export_html(trajectory, path, fps=10.0)
    text = path.read_text(encoding="utf-8")
    viewer_script = VIEWER_SCRIPT.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and text.count(viewer_script) == 1  # meshcat inlined
    ours = text.replace(viewer_script, "")  # the browser tests check what meshcat's script requests
    for external in ("src=", "href=", "@import", "fetch(", "http:", "https:", "ws:"):
        assert external not in ours
    assert os.listdir(tmp_path) == ["run.html"]


def test_html_export_errors_leave_nothing(tmp_path):
    _, trajectory = rolling_trajectory(duration=0.5)
    with pytest.raises(wip_pin.OutputError, match="does not exist"):
        export_html(trajectory, tmp_path / "missing" / "run.html")
    with pytest.raises(wip_pin.OutputError, match="directory"):
        export_html(trajectory, tmp_path)
    with pytest.raises(wip_pin.OutputError, match="cannot write"):
        export_html(trajectory, "/proc/wip_pin_viewer_test.html")  # unwritable, even for root
    with pytest.raises(wip_pin.StateError, match="fps"):
        export_html(trajectory, tmp_path / "run.html", fps=-1.0)
    with pytest.raises(wip_pin.StateError, match="speed"):
        build_html(trajectory, speed=0.0)
    assert os.listdir(tmp_path) == []


def test_grid_cells_are_round_and_the_ground_covers_the_motion(robot_params):
    wip, trajectory = rolling_trajectory(robot_params, speed=1.3, yaw_rate=0.3, duration=5.0, rate=20.0)
    scene = ReplayScene(wip, trajectory, 10.0)
    mantissa = scene.grid_cell / 10.0 ** math.floor(math.log10(scene.grid_cell))
    assert min(abs(mantissa - m) for m in (1.0, 2.0, 5.0)) <= POSE_TOLERANCE
    half_side = 20 * scene.grid_cell  # the ground and the grid: 40 cells
    centre = 0.5 * (scene.framing.lower + scene.framing.upper)
    placed_in_the_world = [t for t in scene.tracks if not t.path.endswith(("/shaft", "/head"))]  # others: local
    for track in placed_in_the_world:
        assert np.all(np.abs(track.position[:, :2] - centre[:2]) <= half_side), track.path


def test_follow_keeps_the_robot_in_view_and_moves_the_ground_under_it():
    """--follow: the robot's nodes stay about their start, the ground and the trail travel back, and the camera
    frames the robot, not the path (a 10 m drive, where the whole path makes the robot a few pixels tall)."""
    from wip_pin.viewer.scene import GROUND, TRAIL, ReplayScene

    wip, trajectory = rolling_trajectory(speed=2.0, duration=5.0, heading=0.3, rate=20.0)
    fixed = ReplayScene(wip, trajectory, 10.0, SceneOptions())
    followed = ReplayScene(wip, trajectory, 10.0, SceneOptions(follow=True))
    travel = followed.q[:, :2] - followed.q[0, :2]
    assert np.linalg.norm(travel[-1]) == pytest.approx(10.0, rel=1e-6)
    body = next(t for t in followed.tracks if t.path.endswith("body_0"))
    body_fixed = next(t for t in fixed.tracks if t.path.endswith("body_0"))
    np.testing.assert_allclose(body.position[:, :2], body_fixed.position[:, :2] - travel, atol=1e-12)
    assert np.max(np.linalg.norm(body.position[:, :2] - body.position[0, :2], axis=1)) < 1e-9
    by_path = {t.path: t for t in followed.tracks}
    np.testing.assert_allclose(by_path[GROUND].position[:, :2] - by_path[GROUND].position[0, :2], -travel)
    np.testing.assert_allclose(by_path[TRAIL].position[:, :2], -travel)
    # the camera: at the robot's scale, and the ground still covers the whole path
    assert np.linalg.norm(followed.framing.camera_position) < 10 * followed.robot_radius
    assert np.linalg.norm(followed.framing.camera_position) < 0.2 * np.linalg.norm(fixed.framing.camera_position)
    assert followed.grid_cell == fixed.grid_cell


def test_html_has_a_heads_up_display_of_the_run():
    from wip_pin.viewer.hud import HUD_ID, OVERLAY_SCRIPT, hud_texts

    wip, trajectory = rolling_trajectory(speed=0.5, duration=2.0, alpha=0.15, rate=50.0)
    text = build_html(trajectory, fps=30.0)
    assert OVERLAY_SCRIPT in text and HUD_ID in OVERLAY_SCRIPT
    texts = hud_texts(trajectory, np.array([0.0, 1.0, 2.0]))
    assert texts[1] == "t 1.00 s   α +0.150 rad   v +0.500 m/s   τ +0.000 / +0.000 N m"
