r"""Closed-loop scenarios with the figures each must meet, and the robustness sweep.

Every scenario runs the LQR of :mod:`wip_pin.simulation.control` on the full
Pinocchio dynamics (:func:`wip_pin.simulation.simulate.simulate`), never on the linear
model, and is judged by :func:`evaluate_scenario`:

=================  ==========================================================
``recover``        from alpha0 = 0.3 rad at rest, back to upright and still,
                   settled within 2.5 s (4 s with a wrong model)
``drive``          ramp to v = 1 m/s (0.5 m/s^2) and hold it, settled within
                   5 s (6.5 s)
``turn``           turn in place at theta_dot = 1 rad/s, settled within 1.5 s
                   (2.5 s)
``figure_eight``   v = 0.5 m/s with theta_dot = +-v/R (R = 1 m), switching
                   after each full circle: tracked on both circles and the
                   path closed within 5 cm
=================  ==========================================================

The figures (named constants below) are requirements stated up front, the
same for every robot: settled (|alpha| below :data:`ALPHA_BAND`, speed and
yaw-rate errors below :data:`VELOCITY_TOLERANCE` and
:data:`YAW_RATE_TOLERANCE` until the end) by the scenario's settling limit,
every motor within its torque limit at every sample, and for the figure
eight a closed path. The settling time, steady-state tracking error and
peak torque are reported for every run.

Robustness: :func:`robustness_corners` builds controller models with every
parameter of :class:`WipParameters` off by +-20 % (all low, all high and
random corners); the LQR designed on such a model, run on the true robot,
must meet the same bands by the scenario's robust deadline.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from wip_pin.engine.model import WipModel
from wip_pin.exceptions import ChoiceError, ParameterError
from wip_pin.robot.parameters import WipParameters
from wip_pin.simulation.control import (
    Controller,
    LqrController,
    LqrWeights,
    SpeedProfile,
    ZeroTorque,
    compute_torque_limit,
    design_lqr,
)
from wip_pin.simulation.simulate import (
    DEFAULT_ATOL,
    DEFAULT_DT,
    DEFAULT_RTOL,
    InitialState,
    SimulationOptions,
    simulate,
)
from wip_pin.simulation.system import ReducedSystem
from wip_pin.simulation.trajectory import Trajectory

#: |alpha| below which the body counts as upright [rad] (0.57 degree).
ALPHA_BAND = 0.01
#: Speed error below which v counts as tracked [m/s] (1 % of the 1 m/s command).
VELOCITY_TOLERANCE = 0.01
#: Yaw-rate error below which theta_dot counts as tracked [rad/s] (1 % of 1 rad/s).
YAW_RATE_TOLERANCE = 0.01
#: Slack on the torque limit when checking the peak torque [N m]: the
#: controller clips exactly, so only rounding may exceed it.
TORQUE_LIMIT_SLACK = 1e-12
#: A motor counts as saturated within this fraction of its limit [-]
#: (the clipped value equals the limit up to rounding).
SATURATION_MARGIN = 1e-9
#: Relative shortfall of a run's end time that counts as ending early [-]
#: (the grid ends exactly at the duration, up to rounding).
END_TIME_TOLERANCE = 1e-9

#: Recovery: initial tilt [rad], settled within [s], run length [s].
RECOVER_ALPHA0 = 0.3
RECOVER_SETTLE = 2.5
#: ... and within [s] when the controller's model is off by +-20 % in every parameter.
RECOVER_ROBUST_SETTLE = 4.0
RECOVER_DURATION = 5.0

#: Drive: commanded speed [m/s], ramp acceleration [m/s^2], settled within [s], run length [s].
DRIVE_SPEED = 1.0
DRIVE_ACCELERATION = 0.5
DRIVE_SETTLE = 5.0
#: ... with a wrong model [s].
DRIVE_ROBUST_SETTLE = 6.5
DRIVE_DURATION = 8.0

#: Turn in place: commanded yaw rate [rad/s], ramp time [s], settled within [s], run length [s].
TURN_RATE = 1.0
TURN_RAMP = 0.5
TURN_SETTLE = 1.5
#: ... with a wrong model [s].
TURN_ROBUST_SETTLE = 2.5
TURN_DURATION = 5.0

#: Figure eight: speed [m/s], circle radius [m], speed ramp [s], straight
#: run after it for the speed to settle before the first circle [s], yaw-rate
#: switch ramp (centred on each switch) [s], settling time after each switch [s].
EIGHT_SPEED = 0.5
EIGHT_RADIUS = 1.0
EIGHT_RAMP = 2.0
EIGHT_STRAIGHT = 3.0
EIGHT_SWITCH_RAMP = 0.5
EIGHT_SWITCH_SETTLE = 3.0
#: The path must come back to its start within this distance [m] (5 % of R).
EIGHT_CLOSURE_TOLERANCE = 0.05
#: Time after the last switch to settle and end the run [s].
EIGHT_TAIL = 4.0

#: Relative error of every parameter of the controller's model in the
#: robustness sweep [-], and the number of random corners besides all-low
#: and all-high.
ROBUSTNESS_FACTOR = 0.2
ROBUSTNESS_RANDOM_CORNERS = 6

#: A free run (no requirements) reports its steady-state errors over its
#: last fifth [-].
FREE_RUN_STEADY_FRACTION = 0.8


@dataclass(frozen=True)
class ScenarioFigures:
    """What a scenario must achieve.

    Attributes:
        settle_within: By this run time [s] the run is settled until its end
            (|alpha| < alpha_band and both tracking errors within tolerance).
        alpha_band: Upright band [rad].
        velocity_tolerance: Speed tracking tolerance [m/s].
        yaw_rate_tolerance: Yaw-rate tracking tolerance [rad/s].
        windows: Further (start, end) intervals [s] where the same bands must
            hold (the circles of the figure eight).
        closure_times: Two run times [s] at which the robot must be at the
            same place, or None.
        closure_tolerance: Largest distance between those places [m].
        robust_settle_within: The settling deadline [s] when the controller's
            model is off by +-:data:`ROBUSTNESS_FACTOR` in every parameter
            (None: the same as ``settle_within``).
    """

    settle_within: float
    alpha_band: float = ALPHA_BAND
    velocity_tolerance: float = VELOCITY_TOLERANCE
    yaw_rate_tolerance: float = YAW_RATE_TOLERANCE
    windows: tuple[tuple[float, float], ...] = ()
    closure_times: tuple[float, float] | None = None
    closure_tolerance: float = EIGHT_CLOSURE_TOLERANCE
    robust_settle_within: float | None = None

    def deadline(self, robust: bool = False) -> float:
        """The settling deadline [s], nominal or robust."""
        if robust and self.robust_settle_within is not None:
            return self.robust_settle_within
        return self.settle_within


@dataclass(frozen=True)
class Scenario:
    """A closed-loop run: start, commands, duration and the figures it must meet.

    Attributes:
        name: Identifier (``--scenario NAME``).
        description: One line for people.
        initial: Initial state.
        reference: Commanded speed and yaw rate.
        duration: Run length [s].
        figures: Requirements, or None for a free run (figures are then
            measured but not judged).
        controller: ``lqr`` or ``none``.
    """

    name: str
    description: str
    initial: InitialState
    reference: SpeedProfile
    duration: float
    figures: ScenarioFigures | None
    controller: str = "lqr"


def _figure_eight() -> Scenario:
    loop = 2.0 * math.pi * EIGHT_RADIUS / EIGHT_SPEED  # time of one circle [s]
    w = EIGHT_SPEED / EIGHT_RADIUS
    half = 0.5 * EIGHT_SWITCH_RAMP
    start = EIGHT_RAMP + EIGHT_STRAIGHT + half  # centre of the first yaw ramp [s]
    switches = (start, start + loop, start + 2.0 * loop)
    times = (
        0.0,
        EIGHT_RAMP,
        switches[0] - half,
        switches[0] + half,
        switches[1] - half,
        switches[1] + half,
        switches[2] - half,
        switches[2] + half,
    )
    yaw = (0.0, 0.0, 0.0, w, w, -w, -w, 0.0)
    speed = (0.0,) + (EIGHT_SPEED,) * 7
    end = switches[2] + EIGHT_TAIL
    figures = ScenarioFigures(
        settle_within=switches[2] + EIGHT_SWITCH_SETTLE,
        windows=(
            (switches[0] + EIGHT_SWITCH_SETTLE, switches[1] - half),
            (switches[1] + EIGHT_SWITCH_SETTLE, switches[2] - half),
        ),
        closure_times=(switches[0], switches[2]),
    )
    return Scenario(
        "figure_eight",
        f"v = {EIGHT_SPEED} m/s, one circle of radius {EIGHT_RADIUS} m to the left, one to the right",
        InitialState(),
        SpeedProfile(times, speed, yaw),
        end,
        figures,
    )


def _builtin_scenarios() -> dict[str, Scenario]:
    ramp = DRIVE_SPEED / DRIVE_ACCELERATION
    return {
        "recover": Scenario(
            "recover",
            f"recover from alpha0 = {RECOVER_ALPHA0} rad at rest and stand still",
            InitialState(alpha=RECOVER_ALPHA0),
            SpeedProfile.constant(),
            RECOVER_DURATION,
            ScenarioFigures(settle_within=RECOVER_SETTLE, robust_settle_within=RECOVER_ROBUST_SETTLE),
        ),
        "drive": Scenario(
            "drive",
            f"drive at {DRIVE_SPEED} m/s (ramp at {DRIVE_ACCELERATION} m/s^2) and stay upright",
            InitialState(),
            SpeedProfile((0.0, ramp), (0.0, DRIVE_SPEED), (0.0, 0.0)),
            DRIVE_DURATION,
            ScenarioFigures(settle_within=DRIVE_SETTLE, robust_settle_within=DRIVE_ROBUST_SETTLE),
        ),
        "turn": Scenario(
            "turn",
            f"turn in place at {TURN_RATE} rad/s and stay upright",
            InitialState(),
            SpeedProfile((0.0, TURN_RAMP), (0.0, 0.0), (0.0, TURN_RATE)),
            TURN_DURATION,
            ScenarioFigures(settle_within=TURN_SETTLE, robust_settle_within=TURN_ROBUST_SETTLE),
        ),
        "figure_eight": _figure_eight(),
    }


#: The built-in scenarios by name.
SCENARIOS: dict[str, Scenario] = _builtin_scenarios()


def get_scenario(name: str) -> Scenario:
    """The built-in scenario ``name``.

    Raises:
        ChoiceError: Listing the valid names.
    """
    if name not in SCENARIOS:
        raise ChoiceError("scenario", name, SCENARIOS)
    return SCENARIOS[name]


def free_scenario(
    alpha0: float,
    duration: float,
    controller: str = "lqr",
    forward_velocity: float = 0.0,
    yaw_rate: float = 0.0,
) -> Scenario:
    """A run from alpha0 at rest with constant commands and no requirements (``--alpha0 ...``)."""
    if controller not in ("lqr", "none"):
        raise ChoiceError("controller", controller, ("lqr", "none"))
    return Scenario(
        "custom",
        f"from alpha0 = {alpha0:g} rad at rest, v_ref = {forward_velocity:g} m/s, "
        f"theta_dot_ref = {yaw_rate:g} rad/s, controller {controller}",
        InitialState(alpha=alpha0),
        SpeedProfile.constant(forward_velocity, yaw_rate),
        duration,
        None,
        controller,
    )


@dataclass(frozen=True)
class ScenarioResult:
    """Figures measured on one closed-loop run, and the verdict.

    Attributes:
        scenario: Scenario name.
        settling_time: Run time [s] from which the run stays settled until
            its end, or None if it never does.
        alpha_error: max |alpha| over the steady phases [rad].
        velocity_error: max |v - v_ref| over the steady phases [m/s].
        yaw_rate_error: max |theta_dot - theta_dot_ref| over the steady phases [rad/s].
        peak_torque: Largest |tau| of either motor [N m].
        torque_limit: The per-motor limit [N m].
        saturated_fraction: Fraction of samples with a motor at its limit [-].
        peak_alpha: Largest |alpha| over the run [rad].
        closure_distance: Distance between the two closure positions [m], or None.
        reached_ground: True if the body hit the ground.
        failures: Requirements not met (empty when passed or not judged).
        judged: False for a free run without figures.
    """

    scenario: str
    settling_time: float | None
    alpha_error: float
    velocity_error: float
    yaw_rate_error: float
    peak_torque: float
    torque_limit: float
    saturated_fraction: float
    peak_alpha: float
    closure_distance: float | None
    reached_ground: bool
    failures: tuple[str, ...] = field(default_factory=tuple)
    judged: bool = True

    @property
    def passed(self) -> bool:
        """True when judged and every requirement is met."""
        return self.judged and not self.failures

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable fields plus ``passed``."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["failures"] = list(self.failures)
        out["passed"] = self.passed
        return out


def _steady_mask(time: np.ndarray, figures: ScenarioFigures | None, robust: bool) -> np.ndarray:
    if figures is None:  # the last fifth of what was run (a fall may end it early)
        return time >= time[0] + FREE_RUN_STEADY_FRACTION * (time[-1] - time[0])
    mask = time >= figures.deadline(robust)
    for start, end in figures.windows:
        mask |= (time >= start) & (time <= end)
    return mask


def evaluate_scenario(
    trajectory: Trajectory, scenario: Scenario, torque_limit: float, robust: bool = False
) -> ScenarioResult:
    """Measure the scenario's figures on a run and judge them against its requirements.

    Args:
        trajectory: The closed-loop run.
        scenario: What it was meant to do.
        torque_limit: Per-motor limit [N m].
        robust: Judge against the robust settling deadline (the controller's
            model was deliberately wrong).

    Returns:
        The :class:`ScenarioResult`.
    """
    figures = scenario.figures
    bands = figures or ScenarioFigures(settle_within=scenario.duration)
    time = trajectory.time
    reference = scenario.reference.sample(time)
    alpha = trajectory.q_paper[:, 3]
    errors = np.abs(
        np.column_stack([alpha, trajectory.nu[:, 1] - reference[:, 0], trajectory.nu[:, 2] - reference[:, 1]])
    )
    limits = np.array([bands.alpha_band, bands.velocity_tolerance, bands.yaw_rate_tolerance])
    outside = np.any(errors >= limits, axis=1)
    reached_ground = trajectory.metadata.get("outcome") == "ground_contact"
    if reached_ground:
        settling_time = None
    elif not np.any(outside):
        settling_time = float(time[0])
    elif outside[-1]:
        settling_time = None
    else:
        last = int(np.nonzero(outside)[0][-1])
        settling_time = float(time[last + 1])
    mask = _steady_mask(time, figures, robust)
    steady = errors[mask] if np.any(mask) else np.full((1, 3), np.inf)
    peak_torque = float(np.max(np.abs(trajectory.tau)))
    saturated = float(np.mean(np.any(np.abs(trajectory.tau) >= torque_limit * (1.0 - SATURATION_MARGIN), axis=1)))
    closure = None
    if figures is not None and figures.closure_times is not None:
        xy = trajectory.q_paper[:, 0:2]
        points = [np.array([np.interp(t, time, xy[:, 0]), np.interp(t, time, xy[:, 1])]) for t in figures.closure_times]
        closure = float(np.linalg.norm(points[1] - points[0]))
    failures: list[str] = []
    if figures is not None:
        if reached_ground:
            failures.append("the body reached the ground")
        if trajectory.time[-1] < scenario.duration * (1.0 - END_TIME_TOLERANCE):
            failures.append(f"the run ended at {trajectory.time[-1]:.3g} s before {scenario.duration:.3g} s")
        deadline = figures.deadline(robust)
        if settling_time is None or settling_time > deadline:
            shown = "never" if settling_time is None else f"at {settling_time:.3g} s"
            failures.append(f"settled {shown}, required by {deadline:.3g} s")
        names = ("|alpha|", "|v - v_ref|", "|theta_dot - theta_dot_ref|")
        for name, value, limit in zip(names, steady.max(axis=0), limits, strict=True):
            if not value < limit:
                failures.append(f"steady {name} = {value:.3g} >= {limit:.3g}")
        if not peak_torque <= torque_limit + TORQUE_LIMIT_SLACK:
            failures.append(f"peak torque {peak_torque:.4g} N m above the limit {torque_limit:.4g} N m")
        if closure is not None and not closure <= figures.closure_tolerance:
            failures.append(f"path closes within {closure:.3g} m, required {figures.closure_tolerance:.3g} m")
    steady_max = steady.max(axis=0)
    return ScenarioResult(
        scenario=scenario.name,
        settling_time=settling_time,
        alpha_error=float(steady_max[0]) if np.isfinite(steady_max[0]) else float(errors[:, 0].max()),
        velocity_error=float(steady_max[1]) if np.isfinite(steady_max[1]) else float(errors[:, 1].max()),
        yaw_rate_error=float(steady_max[2]) if np.isfinite(steady_max[2]) else float(errors[:, 2].max()),
        peak_torque=peak_torque,
        torque_limit=float(torque_limit),
        saturated_fraction=saturated,
        peak_alpha=float(np.max(np.abs(alpha))),
        closure_distance=closure,
        reached_ground=reached_ground,
        failures=tuple(failures),
        judged=figures is not None,
    )


def build_controller(
    scenario: Scenario,
    torque_limit: float,
    model_wip: WipModel,
    weights: LqrWeights | None = None,
) -> LqrController | ZeroTorque:
    """The scenario's controller: an LQR designed on ``model_wip`` with the scenario's reference, or none."""
    if scenario.controller == "none":
        return ZeroTorque()
    return design_lqr(model_wip, torque_limit, scenario.reference, weights)


def run_scenario(
    wip: WipModel,
    scenario: Scenario,
    dt: float | None = None,
    integrator: str = "rk4",
    rtol: float | None = None,
    atol: float | None = None,
    torque_limit: float | None = None,
    model_wip: WipModel | None = None,
    progress: Callable[[float], None] | None = None,
    robust: bool | None = None,
    system: ReducedSystem | None = None,
    controller: Controller | None = None,
    weights: LqrWeights | None = None,
) -> tuple[Trajectory, ScenarioResult]:
    """Run a scenario on the full Pinocchio dynamics of ``wip`` and evaluate it.

    Args:
        wip: The true robot.
        scenario: What to run.
        dt: Step or sample interval [s] (default :data:`wip_pin.simulation.simulate.DEFAULT_DT`).
        integrator: ``rk4`` or ``adaptive``.
        rtol: Adaptive relative tolerance (default the simulator's).
        atol: Adaptive absolute tolerance (default the simulator's).
        torque_limit: Per-motor limit [N m] (default :func:`compute_torque_limit` of ``wip``).
        model_wip: The controller's model (default ``wip`` itself).
        progress: Progress callback (simulated time [s]).
        robust: Judge against the robust settling deadline; default: when
            ``model_wip`` is given (the controller's model is deliberately wrong).
        system: The right-hand side to integrate (default: Pinocchio's reduced
            dynamics; see :mod:`wip_pin.simulation.second_model` for the corrected Case II one).
        controller: A controller of one's own (the ``Controller`` protocol) in place of the
            scenario's.
        weights: Bryson weights of the scenario's LQR (default :class:`LqrWeights`).

    Returns:
        (trajectory, result); the result is also in ``metadata["scenario_result"]``.
    """
    limit = compute_torque_limit(wip) if torque_limit is None else torque_limit
    if controller is None:
        controller = build_controller(scenario, limit, model_wip if model_wip is not None else wip, weights)
    options = SimulationOptions(
        scenario.duration,
        DEFAULT_DT if dt is None else dt,
        integrator,
        DEFAULT_RTOL if rtol is None else rtol,
        DEFAULT_ATOL if atol is None else atol,
    )
    trajectory = simulate(
        wip,
        scenario.initial,
        options,
        controller,
        system=system,
        progress=progress,
        metadata={"scenario": scenario.name, "scenario_description": scenario.description, "torque_limit": limit},
    )
    robust = model_wip is not None if robust is None else robust
    result = evaluate_scenario(trajectory, scenario, limit, robust=robust)
    metadata = {**trajectory.metadata, "scenario_result": result.to_dict()}
    return dataclasses.replace(trajectory, metadata=metadata), result


#: The parameter fields scaled in the robustness sweep: every field.
ROBUSTNESS_FIELDS = tuple(f.name for f in fields(WipParameters))


def scale_parameters(params: WipParameters, factors: dict[str, float]) -> WipParameters:
    """Parameters with each named field multiplied by its factor (``body_inertia`` as a whole).

    Raises:
        ParameterError: When the result is not a physical robot (e.g. a wheel
            whose axial inertia exceeds twice its diametral one).
    """
    changes: dict[str, Any] = {}
    for name, factor in factors.items():
        value = getattr(params, name)
        changes[name] = tuple(factor * x for x in value) if isinstance(value, tuple) else factor * value
    return params.with_values(**changes)


def robustness_corners(
    params: WipParameters,
    factor: float = ROBUSTNESS_FACTOR,
    random_corners: int = ROBUSTNESS_RANDOM_CORNERS,
    seed: int = 0,
) -> list[tuple[str, WipParameters]]:
    """Controller models with every parameter off by +-factor: all low, all high, and random corners.

    Corners that are not physical robots (the triangle inequality of a
    wheel's inertias fails) are skipped and redrawn; the labels spell the
    signs (``+`` high, ``-`` low) in :data:`ROBUSTNESS_FIELDS` order.

    Returns:
        (label, parameters) pairs, all distinct.
    """
    rng = np.random.default_rng(seed)
    n = len(ROBUSTNESS_FIELDS)
    corners: list[tuple[int, ...]] = [(-1,) * n, (1,) * n]
    attempts = 0
    while len(corners) < 2 + random_corners and attempts < 100 * (random_corners + 1):
        attempts += 1
        signs = tuple(int(s) for s in rng.choice((-1, 1), size=n))
        if signs in corners:
            continue
        try:
            scale_parameters(params, {k: 1.0 + s * factor for k, s in zip(ROBUSTNESS_FIELDS, signs, strict=True)})
        except ParameterError:
            continue
        corners.append(signs)
    out = []
    for signs in corners:
        label = "".join("+" if s > 0 else "-" for s in signs)
        factors = {k: 1.0 + s * factor for k, s in zip(ROBUSTNESS_FIELDS, signs, strict=True)}
        out.append((label, scale_parameters(params, factors)))
    return out


__all__ = [
    "ALPHA_BAND",
    "ROBUSTNESS_FACTOR",
    "ROBUSTNESS_FIELDS",
    "SCENARIOS",
    "VELOCITY_TOLERANCE",
    "YAW_RATE_TOLERANCE",
    "Scenario",
    "ScenarioFigures",
    "ScenarioResult",
    "build_controller",
    "evaluate_scenario",
    "free_scenario",
    "get_scenario",
    "robustness_corners",
    "run_scenario",
    "scale_parameters",
]
