"""The run's figure: axes a person can read (torques to scale, robot-sized paths, the heading, the start)."""

import numpy as np
import pytest

import wip_pin
from wip_pin.simulation.plotting import MIN_PATH_SPAN_ROBOTS, NEAR_LIMIT_FRACTION, START_WINDOW, build_figure
from wip_pin.simulation.scenarios import get_scenario, run_scenario


@pytest.fixture(scope="module")
def runs():
    wip = wip_pin.load_wip(wip_pin.WipParameters.default())
    return {name: run_scenario(wip, get_scenario(name))[0] for name in ("recover", "turn", "drive")}


def panel(figure, title_start):
    return next(ax for ax in figure.axes if ax.get_title().startswith(title_start))


def test_torque_axis_is_scaled_to_the_torques(runs):
    for name, trajectory in runs.items():
        ax = panel(build_figure(trajectory), "motor torques")
        low, high = ax.get_ylim()
        peak = float(np.max(np.abs(trajectory.tau)))
        limit = trajectory.metadata["controller"]["torque_limit"]
        near = peak >= NEAR_LIMIT_FRACTION * limit
        limit_lines = [line for line in ax.get_lines() if np.allclose(np.abs(line.get_ydata()), limit)]
        assert bool(limit_lines) == near, name
        if not near:  # the data fill the axis: at most a margin around them
            assert high - low <= 1.5 * (np.max(trajectory.tau) - np.min(trajectory.tau)) + 1e-3 * peak, name
            assert "off scale" in ax.get_title()


def test_the_path_of_a_turn_in_place_is_robot_sized(runs):
    trajectory = runs["turn"]
    ax = panel(build_figure(trajectory), "path")
    size = max(trajectory.params.track_width, trajectory.params.wheel_radius + trajectory.params.com_distance)
    for low, high in (ax.get_xlim(), ax.get_ylim()):
        assert high - low >= MIN_PATH_SPAN_ROBOTS * size * 0.999
    # the drive's path is not shrunk to the robot: it spans its own length
    drive = runs["drive"]
    ax = panel(build_figure(drive), "path")
    travelled = np.ptp(drive.q_paper[:, 0])
    assert ax.get_xlim()[1] - ax.get_xlim()[0] >= travelled


def test_heading_panel_shows_theta(runs):
    trajectory = runs["turn"]
    ax = panel(build_figure(trajectory), "heading")
    (line,) = ax.get_lines()
    np.testing.assert_allclose(line.get_ydata(), np.unwrap(trajectory.q_paper[:, 2]))
    assert abs(line.get_ydata()[-1] - line.get_ydata()[0]) > 0.5  # the turn turns


def test_the_first_second_of_recover_has_its_own_panel(runs):
    trajectory = runs["recover"]
    ax = panel(build_figure(trajectory), "the first")
    assert ax.get_xlim() == (0.0, START_WINDOW)
    (line,) = ax.get_lines()
    window = trajectory.time - trajectory.time[0] <= START_WINDOW
    np.testing.assert_allclose(line.get_ydata(), trajectory.q_paper[window, 3])
    assert trajectory.time[-1] - trajectory.time[0] > 3 * START_WINDOW  # the whole-run panels compress it
