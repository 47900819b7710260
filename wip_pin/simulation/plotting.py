"""Plots of a run: alpha, v, theta_dot, theta, torques, energy, p1/p2 against time, the first second, the path.

Drawn with matplotlib's object API on the Agg canvas (no pyplot, no
display, no global state) and written atomically as PNG. References and
torque limits are drawn when the trajectory's metadata has them (runs of
:func:`wip_pin.simulation.simulate.simulate` with an LQR do).
"""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from wip_pin.atomic import atomic_output
from wip_pin.exceptions import OutputError
from wip_pin.simulation.trajectory import Trajectory

#: Size of the figure [in] and its resolution [dots per inch].
FIGURE_SIZE = (12.0, 16.0)
#: Panels: rows and columns (the last panel holds the text summary).
PANEL_GRID = (5, 2)
#: The torque limit is drawn when the torques reach this fraction of it [-]; further below it would flatten
#: the curves into a line at the middle of the axis.
NEAR_LIMIT_FRACTION = 0.5
#: Length of the panel that spreads the start of a run (recover's transient is over in it) [s].
START_WINDOW = 1.0
#: The path's axes span at least this many robot sizes (track width or body height), so that a run that
#: barely moves (turning in place: 1e-19 m of drift) is not magnified into a scribble [-].
MIN_PATH_SPAN_ROBOTS = 2.0
#: Robot size when the trajectory has no parameters [m].
DEFAULT_ROBOT_SIZE = 0.3
FIGURE_DPI = 100

#: Smallest vertical span of a time plot, in its unit (rad, m/s, rad/s):
#: below it the axis would magnify rounding noise (1e-16) into a curve.
MIN_SPAN = 0.02
#: Smallest vertical span of the energy plot, relative to |E| [-].
MIN_ENERGY_SPAN = 1e-3
#: Smallest vertical span of the momentum plot, relative to the run's
#: momentum scale (``invariants["momentum_scale"]``) [-].
MIN_MOMENTUM_SPAN = 1e-3
#: Characters per line of the summary panel.
SUMMARY_WIDTH = 58


def _floor_span(ax, values: np.ndarray, span: float) -> None:
    """Widen the y-axis to at least ``span`` around the data when the data are flatter than that."""
    low, high = float(np.min(values)), float(np.max(values))
    if high - low < span:
        centre = 0.5 * (low + high)
        ax.set_ylim(centre - 0.5 * span, centre + 0.5 * span)


def _robot_size(trajectory: Trajectory) -> float:
    """A length that stands for the robot on the ground [m]: its track width or its height, the larger."""
    params = trajectory.params
    if params is None:
        return DEFAULT_ROBOT_SIZE
    return max(params.track_width, params.wheel_radius + params.com_distance)


def _torque_limit(trajectory: Trajectory) -> float | None:
    controller = trajectory.metadata.get("controller") or {}
    limit = trajectory.metadata.get(
        "torque_limit", controller.get("torque_limit") if isinstance(controller, dict) else None
    )
    return float(limit) if isinstance(limit, (int, float)) and limit > 0 else None


def _reference(trajectory: Trajectory) -> np.ndarray | None:
    """(N, 2) commanded (v, theta_dot) at the samples, from the metadata, or None."""
    controller = trajectory.metadata.get("controller", {})
    knots = controller.get("reference") if isinstance(controller, dict) else None
    if not knots:
        return None
    t = np.asarray(knots["times"], dtype=float)
    return np.column_stack(
        [
            np.interp(trajectory.time, t, np.asarray(knots["forward_velocity"], dtype=float)),
            np.interp(trajectory.time, t, np.asarray(knots["yaw_rate"], dtype=float)),
        ]
    )


def _summary_lines(trajectory: Trajectory) -> list[str]:
    meta = trajectory.metadata
    lines = [f"scenario: {meta.get('scenario', '-')}", f"outcome: {meta.get('outcome', '-')}"]
    integrator = meta.get("integrator", {})
    if isinstance(integrator, dict) and integrator:
        lines.append(f"integrator: {integrator.get('integrator')}  dt = {integrator.get('dt')} s")
    controller = meta.get("controller", {})
    if isinstance(controller, dict):
        lines.append(f"controller: {controller.get('name', '-')}")
    invariants: dict[str, Any] = meta.get("invariants", {}) or {}
    if invariants:
        lines.append(f"energy balance (rel.): {invariants['energy_balance_relative']:.2e}")
        lines.append(f"contact speed: {invariants['constraint_residual']:.2e} m/s")
        lines.append(f"momentum residual (rel.): {invariants['momentum_relative']:.2e}")
    result: dict[str, Any] = meta.get("scenario_result", {}) or {}
    if result:
        settle = result.get("settling_time")
        lines.append("settling time: " + ("never" if settle is None else f"{settle:.3g} s"))
        lines.append(f"peak torque: {result['peak_torque']:.3g} / {result['torque_limit']:.3g} N m")
        if result.get("judged"):
            lines.append("verdict: " + ("PASS" if result.get("passed") else "FAIL"))
    for event in meta.get("events", []):
        lines.append(str(event.get("message", event.get("kind", ""))))
    return lines


def build_figure(trajectory: Trajectory):
    """The matplotlib Figure of a run (eight panels)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=FIGURE_SIZE, dpi=FIGURE_DPI, layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(*PANEL_GRID)
    t = trajectory.time
    reference = _reference(trajectory)
    title = trajectory.metadata.get("scenario_description") or trajectory.metadata.get("scenario") or "WIP run"
    figure.suptitle(str(title))

    ax = axes[0, 0]
    ax.plot(t, trajectory.q_paper[:, 3], color="tab:blue", label="alpha")
    _floor_span(ax, trajectory.q_paper[:, 3], MIN_SPAN)
    ax.set_ylabel("alpha [rad]")
    ax.set_title("pitch (> 0: COM forward)")

    for ax, column, name, unit, title in (
        (axes[0, 1], 1, "v", "m/s", "forward speed"),
        (axes[1, 0], 2, "theta_dot", "rad/s", "yaw rate"),
    ):
        ax.plot(t, trajectory.nu[:, column], color="tab:blue", label=name)
        if reference is not None:
            ax.plot(t, reference[:, column - 1], color="black", linestyle="--", linewidth=1.0, label=f"{name}_ref")
        _floor_span(ax, trajectory.nu[:, column], MIN_SPAN)
        ax.set_ylabel(f"{name} [{unit}]")
        ax.set_title(title)
        ax.legend(loc="best", fontsize="small")

    ax = axes[1, 1]
    ax.plot(t, np.unwrap(trajectory.q_paper[:, 2]), color="tab:blue")
    _floor_span(ax, trajectory.q_paper[:, 2], MIN_SPAN)
    ax.set_ylabel("θ [rad]")
    ax.set_title("heading (counter-clockwise from x)")

    _torque_panel(axes[2, 0], trajectory, t, _torque_limit(trajectory))

    ax = axes[2, 1]
    ax.plot(t, trajectory.energy, color="tab:purple")
    _floor_span(ax, trajectory.energy, MIN_ENERGY_SPAN * max(float(np.max(np.abs(trajectory.energy))), 1.0))
    ax.set_ylabel("E [J]")
    ax.set_title("mechanical energy")
    ax.ticklabel_format(useOffset=False, axis="y")

    ax = axes[3, 0]
    ax.plot(t, trajectory.momenta[:, 0], color="tab:brown", label="p1 (forward)")
    ax.plot(t, trajectory.momenta[:, 1], color="tab:cyan", label="p2 (yaw)")
    invariants = trajectory.metadata.get("invariants") or {}
    scale = invariants.get("momentum_scale") if isinstance(invariants, dict) else None
    if isinstance(scale, (int, float)) and scale > 0:
        _floor_span(ax, trajectory.momenta, MIN_MOMENTUM_SPAN * scale)
    ax.set_ylabel("p [kg m^2/s]")
    ax.set_title("nonholonomic momenta")
    ax.legend(loc="best", fontsize="small")

    _start_panel(axes[3, 1], trajectory)

    ax = axes[4, 0]
    x, y = trajectory.q_paper[:, 0], trajectory.q_paper[:, 1]
    ax.plot(x, y, color="tab:blue")
    ax.plot(x[:1], y[:1], marker="o", color="tab:green", linestyle="none", label="start")
    ax.plot(x[-1:], y[-1:], marker="s", color="tab:red", linestyle="none", label="end")
    ax.set_aspect("equal", adjustable="datalim")
    # at least a robot-sized square about the path's centre, as data limits (the equal aspect adjusts them)
    span = MIN_PATH_SPAN_ROBOTS * _robot_size(trajectory)
    centre = 0.5 * np.array([np.min(x) + np.max(x), np.min(y) + np.max(y)])
    ax.update_datalim([centre - 0.5 * span, centre + 0.5 * span])
    ax.autoscale_view()
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("path of the axle midpoint")
    ax.legend(loc="best", fontsize="small")

    ax = axes[4, 1]
    ax.axis("off")
    lines = [part for line in _summary_lines(trajectory) for part in textwrap.wrap(line, SUMMARY_WIDTH)]
    ax.text(0.0, 1.0, "\n".join(lines), va="top", ha="left", family="monospace", fontsize=9)

    for ax in axes.flat[:8]:
        ax.set_xlabel("t [s]")
        ax.grid(True, alpha=0.3)
    axes[4, 0].grid(True, alpha=0.3)
    return figure


def _torque_panel(ax, trajectory: Trajectory, t: np.ndarray, limit: float | None) -> None:
    """The motor torques on an axis scaled to them; the limit drawn only when they come near it."""
    ax.plot(t, trajectory.tau[:, 0], color="tab:orange", label="left")
    ax.plot(t, trajectory.tau[:, 1], color="tab:green", linestyle="-.", label="right")
    peak = float(np.max(np.abs(trajectory.tau))) if len(t) else 0.0
    if limit is not None and peak >= NEAR_LIMIT_FRACTION * limit:
        for sign in (1.0, -1.0):
            ax.axhline(sign * limit, color="tab:red", linestyle=":", linewidth=1.0)
        ax.set_title(f"motor torques (dotted: limit ±{limit:.3g} N m)")
    else:
        _floor_span(ax, trajectory.tau, MIN_SPAN * max(peak, 1e-3))
        suffix = f" (limit ±{limit:.3g} N m, off scale)" if limit is not None else ""
        ax.set_title("motor torques" + suffix)
    ax.set_ylabel("τ [N m]")
    ax.legend(loc="best", fontsize="small")


def _start_panel(ax, trajectory: Trajectory) -> None:
    """The pitch and the torques over the first second, where a recovery happens."""
    t = trajectory.time - trajectory.time[0]
    window = t <= START_WINDOW
    ax.plot(t[window], trajectory.q_paper[window, 3], color="tab:blue", label="α [rad]")
    ax.set_ylabel("α [rad]")
    _floor_span(ax, trajectory.q_paper[window, 3], MIN_SPAN)
    ax.set_xlim(0.0, START_WINDOW)
    torque = ax.twinx()
    torque.plot(t[window], trajectory.tau[window].sum(axis=1), color="tab:orange", linestyle="--", label="τ₁ + τ₂")
    torque.set_ylabel("τ₁ + τ₂ [N m]")
    ax.set_title(f"the first {START_WINDOW:g} s: pitch and total torque (dashed)")


#: File extensions of the figure, and the matplotlib format each is written in.
PLOT_FORMATS = {".png": "png", ".jpg": "jpeg", ".jpeg": "jpeg", ".pdf": "pdf", ".svg": "svg"}


def plot_format(path: str | Path) -> str:
    """The matplotlib format named by the extension of ``path``.

    Raises:
        OutputError: For an extension that is not a figure format.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in PLOT_FORMATS:
        raise OutputError(
            str(path), f"extension '{suffix}' is not a figure format: use one of {', '.join(PLOT_FORMATS)}"
        )
    return PLOT_FORMATS[suffix]


def render_plot(trajectory: Trajectory, stream: BinaryIO, file_format: str = "png") -> None:
    """Write the figure of a run to a binary stream in ``file_format`` (see :data:`PLOT_FORMATS`)."""
    figure = build_figure(trajectory)
    figure.savefig(stream, format=file_format)


def write_plot(trajectory: Trajectory, path: str | Path) -> None:
    """Write the figure of a run to ``path`` atomically, in the format its extension names.

    Raises:
        OutputError: For an extension that is not a figure format, or when
            the file cannot be written.
    """
    file_format = plot_format(path)
    with atomic_output(path) as stream:
        render_plot(trajectory, stream, file_format)


__all__ = [
    "FIGURE_DPI",
    "FIGURE_SIZE",
    "PANEL_GRID",
    "PLOT_FORMATS",
    "build_figure",
    "plot_format",
    "render_plot",
    "write_plot",
]
