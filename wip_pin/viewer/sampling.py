"""The trajectory resampled at the replay's frame rate.

A trajectory is sampled wherever its integrator put the samples; a replay
needs the robot at evenly spaced instants. Configurations are interpolated
on the configuration manifold (``pinocchio.interpolate``: cos/sin pairs stay
on the unit circle, angles take the short way), reduced velocities linearly.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from wip_pin.engine.model import WipModel
from wip_pin.exceptions import StateError
from wip_pin.simulation.trajectory import Trajectory

#: Highest frame rate a replay accepts [frames/s] (a browser shows at most 60
#: to 240; more only makes the file larger).
MAX_FPS = 240.0
#: Most frames one replay may hold (about 28 minutes at 60 fps; the HTML
#: file grows by about 0.6 kB a frame).
MAX_FRAMES = 100_000
#: Slack when deciding whether the last frame lands on the trajectory's end,
#: relative to a frame period [-] (absorbs the rounding of k / fps).
FRAME_TIME_SLACK = 1e-9


def check_frame_rate(fps: float, name: str = "fps") -> float:
    """``fps`` as a float, or :class:`StateError` unless 0 < fps <= :data:`MAX_FPS`."""
    if isinstance(fps, bool) or not isinstance(fps, (int, float, np.floating, np.integer)):
        raise StateError(name, fps, f"a frame rate in (0, {MAX_FPS:g}] frames per second")
    value = float(fps)
    if not (math.isfinite(value) and 0.0 < value <= MAX_FPS):
        raise StateError(name, fps, f"a frame rate in (0, {MAX_FPS:g}] frames per second")
    return value


def compute_frame_times(duration: float, fps: float) -> np.ndarray:
    """Frame instants 0, 1/fps, 2/fps, ... and the end ``duration`` itself [s].

    Args:
        duration: Length of the trajectory [s] (0 for a single sample).
        fps: Frames per second of trajectory time.

    Returns:
        (K,) increasing times from 0 to ``duration`` inclusive.

    Raises:
        StateError: When the replay would hold more than :data:`MAX_FRAMES` frames.
    """
    fps = check_frame_rate(fps)
    count = math.floor(duration * fps * (1.0 + FRAME_TIME_SLACK)) + 1
    if count > MAX_FRAMES:
        raise StateError("fps", fps, f"at most {MAX_FRAMES / max(duration, 1e-300):.3g} fps for a {duration:g} s run")
    times = np.arange(count, dtype=float) / fps
    if duration - times[-1] > FRAME_TIME_SLACK / fps:
        times = np.append(times, duration)
    else:
        times[-1] = duration  # the last frame lands on the end, up to rounding
    return times


def check_trajectory_robot(wip: WipModel, trajectory: Trajectory) -> None:
    """Raise :class:`StateError` unless the trajectory's configurations fit the model."""
    if trajectory.q.shape[1] != wip.model.nq:
        raise StateError(
            "trajectory.q",
            f"{trajectory.q.shape[1]} columns",
            f"configurations of this robot's size nq = {wip.model.nq}",
        )


def sample_trajectory(wip: WipModel, trajectory: Trajectory, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Configurations and reduced velocities at ``times`` (seconds from the trajectory's start).

    Args:
        wip: The robot the trajectory was computed for.
        trajectory: The run.
        times: (K,) instants in [0, duration] [s].

    Returns:
        (q (K, nq) normalised Pinocchio configurations, nu (K, 3)
        (alpha_dot, v, theta_dot)).
    """
    check_trajectory_robot(wip, trajectory)
    model = wip.model
    sample_times = trajectory.time - trajectory.time[0]
    n = len(sample_times)
    q = np.empty((len(times), model.nq))
    nu = np.empty((len(times), 3))
    if n == 1:
        q[:] = pin.normalize(model, trajectory.q[0])
        nu[:] = trajectory.nu[0]
        return q, nu
    index = np.clip(np.searchsorted(sample_times, times, side="right") - 1, 0, n - 2)
    span = sample_times[index + 1] - sample_times[index]
    fraction = np.clip((times - sample_times[index]) / span, 0.0, 1.0)
    for k, (i, u) in enumerate(zip(index, fraction, strict=True)):
        q[k] = pin.normalize(model, pin.interpolate(model, trajectory.q[i], trajectory.q[i + 1], float(u)))
    nu[:] = (1.0 - fraction)[:, None] * trajectory.nu[index] + fraction[:, None] * trajectory.nu[index + 1]
    return q, nu


__all__ = [
    "MAX_FPS",
    "MAX_FRAMES",
    "check_frame_rate",
    "check_trajectory_robot",
    "compute_frame_times",
    "sample_trajectory",
]
