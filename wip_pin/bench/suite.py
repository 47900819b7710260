r"""The measurements behind ``wip-pin bench`` and ``benchmarks/``: one table, ratios against same-process baselines.

Each ``bench_*`` function measures one figure of the performance targets and
returns :class:`BenchRow` s; :func:`run_benchmarks` runs them all and gives a
:class:`BenchReport` (table, JSON). Every time is a median over interleaved
rounds (:mod:`wip_pin.bench.timing`), and every figure that can be is a ratio
against a baseline timed in the same process, in the same rounds:

=====================  =================================================  ==============
figure                 measured                                           target
=====================  =================================================  ==============
reduced dynamics       ``WipModel.reduced_accelerations`` and the         <= 2.5x pin.aba
                       simulator's ``ReducedDynamics.velocity_accelerations``
                       vs ``pin.aba`` on the same 6-DoF model (floor: the
                       evaluator's own Pinocchio calls)
check throughput       ``run_check`` (every entry and reading, the        >= 20,000 states/s
                       dimensional analysis included), states per second
simulation             ``simulate`` 10 s at 1 kHz, RK4, LQR: wall time,   <= 0.5 s, <= 3x
                       and against the same run on the corrected Case II
                       closed-form system (the hand-written floor)
replay export          ``export_html`` of 10 s at 60 fps: time, size      <= 2 s, <= 2 MB
scaling                check cost per state against the number of         linear
                       states
rolling                the general rolling engine's reduced dynamics      <= 3x pin.aba
                       (disc, TIAGo nv 51, Upkie) vs pin.aba of the same
                       model
=====================  =================================================  ==============

``quick=True`` runs every row with few iterations and smaller sizes (a
smoke run of a few seconds for CI): its figures are not the targets' and
are reported with the verdict ``smoke``.
"""

from __future__ import annotations

import math
import platform
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from wip_pin.bench.rows import BenchRow, _us, _verdict
from wip_pin.bench.timing import compare_interleaved, cpu_model, time_batch
from wip_pin.engine.model import WipModel, load_wip
from wip_pin.robot.parameters import WipParameters
from wip_pin.simulation.trajectory import Trajectory

#: The performance targets (docs/performance.md).
REDUCED_DYNAMICS_TARGET = 2.5  # x pin.aba
CHECK_THROUGHPUT_TARGET = 20_000.0  # states/s
SIMULATION_TIME_TARGET = 0.5  # s, for 10 s at 1 kHz
SIMULATION_FLOOR_TARGET = 3.0  # x the corrected Case II run
REPLAY_TIME_TARGET = 2.0  # s, for 10 s at 60 fps
REPLAY_SIZE_TARGET = 2.0  # MB
#: Largest growth of the per-state cost of the check from the middle to the
#: largest sample size that still counts as linear [-] (a quadratic term
#: would double it with each fourfold size; noise moves it by ~10 %).
LINEAR_SCALING_TARGET = 1.3

#: The simulated run: 10 s at 1 kHz, RK4.
SIMULATION_DURATION = 10.0  # [s]
SIMULATION_DT = 1e-3  # [s]
#: The replay: 10 s at 60 fps, from a trajectory sampled at 200 Hz.
REPLAY_DURATION = 10.0  # [s]
REPLAY_FPS = 60.0  # [1/s]
REPLAY_SAMPLE_RATE = 200.0  # [Hz]

#: The reduced-dynamics state of the micro-benchmark, an ordinary one: alpha
#: [rad], nu = (alpha_dot [rad/s], v [m/s], theta_dot [rad/s]), tau [N m].
BENCH_ALPHA = 0.2
BENCH_NU = (0.1, 0.5, 0.3)
BENCH_TAU = (0.05, -0.02)


@dataclass
class BenchReport:
    """Every row of one run, with the machine it ran on."""

    rows: list[BenchRow]
    cpu: str
    python: str
    versions: dict[str, str]
    quick: bool
    seconds: float
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "cpu": self.cpu,
            "python": self.python,
            "versions": self.versions,
            "quick": self.quick,
            "seconds": self.seconds,
            "rows": [asdict(row) for row in self.rows],
            "notes": list(self.notes),
        }

    def table(self) -> str:
        """The table for people (one row per figure)."""
        header = ("figure", "measured", "target", "verdict", "baseline and raw times")
        cells = [header]
        for row in self.rows:
            cells.append((row.name, f"{_format_value(row.value)} {row.unit}", row.target, row.verdict, row.detail))
        widths = [max(len(c[i]) for c in cells) for i in range(4)]
        lines = [
            f"wip-pin bench{' --quick (smoke run: not the targets conditions)' if self.quick else ''}",
            f"CPU: {self.cpu}; Python {self.python}; " + ", ".join(f"{k} {v}" for k, v in self.versions.items()),
            "",
        ]
        for k, c in enumerate(cells):
            lines.append("  ".join(c[i].ljust(widths[i]) for i in range(4)) + "  " + c[4])
            if k == 0:
                lines.append("  ".join("-" * w for w in widths) + "  " + "-" * len(header[4]))
        missed = [r.name for r in self.rows if r.verdict == "MISS"]
        lines.append("")
        lines.extend(self.notes)
        if not self.quick:
            lines.append(f"{len(missed)} target(s) missed" + (f": {', '.join(missed)}" if missed else ""))
        lines.append(f"measured in {self.seconds:.1f} s")
        return "\n".join(lines) + "\n"


def _format_value(value: float) -> str:
    if value != value:
        return "nan"
    if abs(value) >= 1000:
        return f"{value:,.0f}"
    if abs(value) >= 10:
        return f"{value:.1f}"
    return f"{value:.3g}" if abs(value) < 0.01 else f"{value:.2f}"


# -- reduced dynamics --------------------------------------------------------------


def bench_reduced_dynamics(wip: WipModel, quick: bool = False) -> list[BenchRow]:
    """Reduced dynamics of one state against ``pin.aba`` on the same model, and the evaluator's Pinocchio floor."""
    from wip_pin.engine.constraints import compute_constraint_matrix
    from wip_pin.engine.kkt import bind_constrained_accelerations

    model, data = wip.model, wip.model.createData()
    evaluator = wip.reduced_dynamics
    q = wip.configuration(alpha=BENCH_ALPHA)
    nu = np.array(BENCH_NU)
    tau = np.array(BENCH_TAU)
    v = evaluator.S @ nu
    generalized = wip.generalized_torque(*BENCH_TAU)
    A = compute_constraint_matrix(wip, q)
    zero = np.zeros(A.shape[0])
    solve = bind_constrained_accelerations(model, data)
    scalars = (BENCH_ALPHA, *BENCH_NU, *BENCH_TAU)

    def pinocchio_calls() -> np.ndarray:
        # the evaluator's own Pinocchio work: M and h, then the KKT solve that reads them
        pin.crba(model, data, q)
        pin.nonLinearEffects(model, data, q, v)
        return solve(generalized, A, zero)

    comparison = compare_interleaved(
        {
            "aba": lambda: pin.aba(model, data, q, v, generalized),
            "pinocchio_calls": pinocchio_calls,
            "accelerations": lambda: evaluator.accelerations(q, nu, tau),
            "velocity_accelerations": lambda: evaluator.velocity_accelerations(q, v, *BENCH_TAU),
            "reduced_accelerations": lambda: wip.reduced_accelerations(*scalars),
        },
        rounds=3 if quick else 15,
        round_seconds=0.005 if quick else 0.04,
    )
    aba = comparison["aba"].median
    calls = comparison.ratio("pinocchio_calls", "aba")
    rows = []
    for name, label in (
        ("reduced_accelerations", "reduced dynamics: WipModel.reduced_accelerations (validated floats)"),
        ("velocity_accelerations", "reduced dynamics: ReducedDynamics.velocity_accelerations (the simulator's)"),
        ("accelerations", "reduced dynamics: ReducedDynamics.accelerations (q, nu, tau arrays)"),
    ):
        ratio = comparison.ratio(name, "aba")
        rows.append(
            BenchRow(
                label,
                ratio,
                "x pin.aba",
                f"<= {REDUCED_DYNAMICS_TARGET:g}",
                _verdict(ratio <= REDUCED_DYNAMICS_TARGET, quick),
                f"{_us(comparison[name].median)} vs pin.aba {_us(aba)}; {ratio / calls:.2f}x its own Pinocchio calls",
            )
        )
    rows.append(
        BenchRow(
            "floor: the evaluator's Pinocchio calls (crba, nonLinearEffects, KKT from data)",
            calls,
            "x pin.aba",
            "",
            "-",
            f"{_us(comparison['pinocchio_calls'].median)}: what is left above it is Python",
        )
    )
    return rows


# -- consistency check -------------------------------------------------------------


def _time_check(wip: WipModel, states: int, seed: int = 0, jobs: int | None = None) -> float:
    from wip_pin.paper import run_check

    start = time.perf_counter()
    report = run_check(wip, states=states, seed=seed, jobs=jobs)
    elapsed = time.perf_counter() - start
    if report.failures_of_corrections:
        names = ", ".join(r.entry.id for r in report.failures_of_corrections)
        raise RuntimeError(f"the check failed while being timed: {names}")
    return elapsed


def bench_check_throughput(wip: WipModel, quick: bool = False) -> list[BenchRow]:
    """States per second of ``run_check`` (all entries, all readings, dimensional analysis).

    As a user runs it (one worker process per usable CPU, one chunk of states each at a time), and in
    one process, interleaved.
    """
    from wip_pin.paper.check import CHUNK_STATES
    from wip_pin.workers import usable_cpus

    states = 1024 if quick else 2 * CHUNK_STATES
    repeats = 1 if quick else 3
    _time_check(wip, 64)  # imports, registry, first-call caches
    model, data = wip.model, wip.model.createData()
    q = wip.configuration(alpha=0.2)
    v = wip.reduced_dynamics.S @ np.array([0.1, 0.5, 0.3])
    tau = np.zeros(model.nv)
    times, single, aba_times = [], [], []
    for _ in range(repeats):
        aba_times.append(time_batch(lambda: pin.aba(model, data, q, v, tau), 2000))
        times.append(_time_check(wip, states))
        single.append(_time_check(wip, states, jobs=1))
    elapsed = float(np.median(times))
    one_process = float(np.median(single))
    aba = float(np.median(aba_times))
    throughput = states / elapsed
    workers = min(usable_cpus(), -(-states // CHUNK_STATES))
    from wip_pin.paper import REGISTRY
    from wip_pin.paper.readings import ALL_READINGS

    what = f"{states} states, {len(REGISTRY.entries)} entries x {len(ALL_READINGS)} readings, units"
    return [
        BenchRow(
            f"check throughput ({what})",
            throughput,
            "states/s",
            f">= {CHECK_THROUGHPUT_TARGET:,.0f}",
            _verdict(throughput >= CHECK_THROUGHPUT_TARGET, quick),
            f"{elapsed:.3f} s (median of {repeats}) in {workers} process(es); in one process "
            f"{states / one_process:,.0f} states/s ({one_process:.3f} s), one state costing "
            f"{one_process / states / aba:.0f} pin.aba ({_us(aba)})",
        )
    ]


# -- simulation --------------------------------------------------------------------


def _closed_loop(wip: WipModel):
    from wip_pin.simulation.control import SpeedProfile, compute_torque_limit, design_lqr
    from wip_pin.simulation.system import InitialState

    controller = design_lqr(wip, compute_torque_limit(wip), SpeedProfile((0.0, 2.0), (0.0, 1.0), (0.0, 0.5)))
    return controller, InitialState(alpha=0.1)


def bench_simulation(wip: WipModel, quick: bool = False) -> list[BenchRow]:
    """``simulate`` of 10 s at 1 kHz (RK4, LQR) against the same run of the corrected Case II system."""
    from wip_pin.simulation.second_model import CorrectedCase2System
    from wip_pin.simulation.simulate import SimulationOptions, simulate
    from wip_pin.simulation.system import PinocchioMotion, PinocchioReducedSystem

    duration = 0.5 if quick else SIMULATION_DURATION
    rounds = 1 if quick else 3
    controller, initial = _closed_loop(wip)
    options = SimulationOptions(duration=duration, dt=SIMULATION_DT, integrator="rk4")
    case2 = CorrectedCase2System(wip)
    simulate(wip, initial, SimulationOptions(duration=0.05, dt=SIMULATION_DT), controller)  # warm caches
    model, data = wip.model, wip.model.createData()
    q = wip.configuration(alpha=BENCH_ALPHA)
    v = wip.reduced_dynamics.S @ np.array(BENCH_NU)
    generalized = wip.generalized_torque(*BENCH_TAU)
    ours, floor, integration, aba_times = [], [], [], []
    for _ in range(rounds):
        # pin.aba around each run, so that the cost of one field evaluation reads in its units
        aba_times.append(time_batch(lambda: pin.aba(model, data, q, v, generalized), 2000))
        start = time.perf_counter()
        trajectory = simulate(wip, initial, options, controller)
        ours.append(time.perf_counter() - start)
        integration.append(trajectory.metadata["integration_wall_time"])
        start = time.perf_counter()
        simulate(wip, initial, options, controller, system=case2)
        floor.append(time.perf_counter() - start)
        aba_times.append(time_batch(lambda: pin.aba(model, data, q, v, generalized), 2000))
    wall = float(np.median(ours))
    aba = float(np.median(aba_times))
    ratio = float(np.median([a / b for a, b in zip(ours, floor, strict=True)]))
    samples = len(trajectory)
    # the right-hand sides alone, one call each
    system = PinocchioReducedSystem(wip)
    state = system.initial_state(initial)
    state2 = case2.initial_state(initial)
    motion = PinocchioMotion(wip)
    rhs = compare_interleaved(
        {
            "pinocchio": lambda: system.derivative(state, 0.05, -0.02, motion),
            "case2": lambda: case2.derivative(state2, 0.05, -0.02, motion),
        },
        rounds=3 if quick else 9,
        round_seconds=0.005 if quick else 0.03,
    )
    evaluations = trajectory.metadata["rhs_evaluations"]
    real_time = duration / wall
    return [
        BenchRow(
            f"simulation: simulate() {duration:g} s at 1 kHz, RK4, LQR (wall time)",
            wall,
            "s",
            f"<= {SIMULATION_TIME_TARGET:g}",
            _verdict(wall <= SIMULATION_TIME_TARGET, quick),
            f"{real_time:.1f}x real time; integration {float(np.median(integration)):.3f} s for {evaluations} RHS "
            f"calls ({float(np.median(integration)) / evaluations * 1e6:.1f} us each = "
            f"{float(np.median(integration)) / evaluations / aba:.1f} pin.aba of {_us(aba)}), {samples} samples, "
            f"samples and invariants {wall - float(np.median(integration)):.3f} s",
        ),
        BenchRow(
            "simulation: same run / same run on the corrected Case II system",
            ratio,
            "x",
            f"<= {SIMULATION_FLOOR_TARGET:g}",
            _verdict(ratio <= SIMULATION_FLOOR_TARGET, quick),
            f"Case II run {float(np.median(floor)):.3f} s (median of {rounds})",
        ),
        BenchRow(
            "simulation: Pinocchio RHS / corrected Case II RHS (one derivative call)",
            rhs.ratio("pinocchio", "case2"),
            "x",
            "",
            "-",
            f"{_us(rhs['pinocchio'].median)} vs {_us(rhs['case2'].median)}",
        ),
    ]


# -- replay export -----------------------------------------------------------------


def circle_trajectory(
    params: WipParameters,
    duration: float,
    speed: float = 0.8,
    yaw_rate: float = 0.6,
    alpha: float = 0.1,
    sample_rate: float = REPLAY_SAMPLE_RATE,
) -> Trajectory:
    """The robot rolling on a circle at constant speed and pitch, in closed form (no simulator).

    Args:
        params: The robot.
        duration: Length [s].
        speed: Forward speed [m/s].
        yaw_rate: Yaw rate [rad/s], nonzero.
        alpha: Constant pitch [rad].
        sample_rate: Samples per second [Hz].
    """
    from wip_pin.engine.constraints import compute_distribution_basis
    from wip_pin.engine.coordinates import paper_configuration
    from wip_pin.engine.dynamics import compute_energy

    wip = load_wip(params)
    time_ = np.arange(round(duration * sample_rate) + 1) / sample_rate
    half, r = wip.track_width / 2.0, wip.wheel_radius
    theta = yaw_rate * time_
    x = speed / yaw_rate * np.sin(theta)
    y = speed / yaw_rate * (1.0 - np.cos(theta))
    q = np.array(
        [
            wip.configuration(
                x=xk,
                y=yk,
                theta=tk,
                alpha=alpha,
                phi_left=(speed - yaw_rate * half) * t / r,
                phi_right=(speed + yaw_rate * half) * t / r,
            )
            for xk, yk, tk, t in zip(x, y, theta, time_, strict=True)
        ]
    )
    n = len(time_)
    nu = np.tile([0.0, speed, yaw_rate], (n, 1))
    S = compute_distribution_basis(wip, q[0], "body")
    energy = np.full(n, compute_energy(wip, q[0], S @ nu[0]))
    return Trajectory(
        time=time_,
        q=q,
        q_paper=np.array([paper_configuration(wip.layout, qk) for qk in q]),
        nu=nu,
        tau=np.zeros((n, 2)),
        energy=energy,
        momenta=np.zeros((n, 2)),
        constraint_residual=np.zeros(n),
        urdf=wip.urdf,
        params=params,
        gravity=params.gravity,
        metadata={"integrator": "closed form"},
    )


def measure_export(trajectory: Trajectory, fps: float, repeat: int, directory: Path, options=None) -> dict[str, float]:
    """Export ``trajectory`` ``repeat + 1`` times: size [MB], first, best and median time [s] after the first."""
    from wip_pin.viewer import export_html

    path = directory / "replay.html"
    times = []
    for _ in range(repeat + 1):
        start = time.perf_counter()
        export_html(trajectory, path, fps=fps, options=options)
        times.append(time.perf_counter() - start)
    later = times[1:] or times
    return {
        "megabytes": path.stat().st_size / 1e6,
        "first": times[0],
        "best": min(later),
        "median": float(np.median(later)),
    }


def bench_replay_export(params: WipParameters, quick: bool = False) -> list[BenchRow]:
    """``export_html`` of 10 s at 60 fps (all markers): time and size."""
    duration = 2.0 if quick else REPLAY_DURATION
    trajectory = circle_trajectory(params, duration)
    with tempfile.TemporaryDirectory() as directory:
        figures = measure_export(trajectory, REPLAY_FPS, 1 if quick else 5, Path(directory))
    frames = math.floor(duration * REPLAY_FPS) + 1
    return [
        BenchRow(
            f"replay export: export_html {duration:g} s at 60 fps (time)",
            figures["median"],
            "s",
            f"<= {REPLAY_TIME_TARGET:g}",
            _verdict(figures["median"] <= REPLAY_TIME_TARGET, quick),
            f"{frames} frames; best {figures['best']:.3f} s, first (imports, caches) {figures['first']:.3f} s",
        ),
        BenchRow(
            f"replay export: export_html {duration:g} s at 60 fps (file size)",
            figures["megabytes"],
            "MB",
            f"<= {REPLAY_SIZE_TARGET:g}",
            _verdict(figures["megabytes"] <= REPLAY_SIZE_TARGET, quick),
            "self-contained HTML (meshcat viewer + animation)",
        ),
    ]


# -- scaling -----------------------------------------------------------------------


#: Runs of the check per size in the scaling figure; the least is kept.
SCALING_REPEATS = 2


def bench_check_scaling(wip: WipModel, quick: bool = False) -> list[BenchRow]:
    """Cost of the check against the number of states: marginal cost per state at growing sizes."""
    # quick: steps large enough that the marginal cost (a difference of two run times) stands above
    # the timing noise: 256 and 1024 states, one chunk each, are only ~30 ms apart
    sizes = (512, 2048, 8192) if quick else (2048, 8192, 32768)
    _time_check(wip, 64)
    # the least of two runs per size: a marginal cost is a difference of run times, and one pause in
    # the smaller run (a garbage collection, another process) can swamp it: a full test-suite run once
    # read a negative one
    # in one process: the algorithm's scaling, not the workers'
    times = [min(_time_check(wip, n, jobs=1) for _ in range(SCALING_REPEATS)) for n in sizes]
    rows = []
    marginal = []
    for k in range(1, len(sizes)):
        marginal.append((times[k] - times[k - 1]) / (sizes[k] - sizes[k - 1]))
    growth = marginal[-1] / marginal[0]
    detail = "; ".join(f"{n} states {t:.3f} s" for n, t in zip(sizes, times, strict=True))
    rows.append(
        BenchRow(
            f"scaling: check marginal cost per state, {sizes[1]}->{sizes[2]} / {sizes[0]}->{sizes[1]} states",
            growth,
            "x",
            f"<= {LINEAR_SCALING_TARGET:g}",
            _verdict(growth <= LINEAR_SCALING_TARGET, quick),
            detail + f"; marginal {marginal[0] * 1e6:.1f} -> {marginal[-1] * 1e6:.1f} us/state",
        )
    )
    return rows


# -- everything --------------------------------------------------------------------

#: The benchmark groups in table order: name -> runner(wip, quick).
GROUPS: dict[str, Callable[[WipModel, bool], list[BenchRow]]] = {
    "reduced": bench_reduced_dynamics,
    "check": bench_check_throughput,
    "simulation": bench_simulation,
    "replay": lambda wip, quick: bench_replay_export(wip.params or WipParameters.default(), quick),
    "scaling": lambda wip, quick: bench_check_scaling(wip, quick),
    "rolling": lambda wip, quick: _bench_rolling(quick),
}


def _bench_rolling(quick: bool) -> list[BenchRow]:
    from wip_pin.bench.rolling_rows import bench_rolling  # imports the engine's example robots only when run

    return bench_rolling(quick)


def run_benchmarks(
    quick: bool = False,
    groups: list[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> BenchReport:
    """Run the benchmark groups (default all) on the default robot.

    Args:
        quick: Smoke run (few iterations, small sizes).
        groups: Names from :data:`GROUPS`.
        progress: Called with each group's name before it runs.
    """
    start = time.perf_counter()
    wip = load_wip(WipParameters.default())
    rows: list[BenchRow] = []
    for name in groups or list(GROUPS):
        if progress is not None:
            progress(name)
        rows.extend(GROUPS[name](wip, quick))
    for row in rows:
        if not math.isfinite(row.value):
            raise RuntimeError(f"benchmark row {row.name!r} measured {row.value}")
    versions = {"pin": pin.__version__, "numpy": np.__version__}
    notes = [
        "Ratios are medians over interleaved rounds against the baseline in the same process; see docs/performance.md."
    ]
    seconds = time.perf_counter() - start
    return BenchReport(rows, cpu_model(), platform.python_version(), versions, quick, seconds, notes)


__all__ = [
    "GROUPS",
    "BenchReport",
    "BenchRow",
    "bench_check_scaling",
    "bench_check_throughput",
    "bench_reduced_dynamics",
    "bench_replay_export",
    "bench_simulation",
    "circle_trajectory",
    "measure_export",
    "run_benchmarks",
]
