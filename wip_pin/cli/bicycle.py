"""``wip-pin bicycle``: the Whipple bicycle's benchmark (Meijaard et al. 2007) through the rolling engine."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from wip_pin.atomic import write_text_atomic
from wip_pin.cli.common import check_output_targets
from wip_pin.exceptions import StateError

#: Speeds [m/s] whose eigenvalues are printed (those inside --speeds).
PRINTED_SPEEDS = tuple(float(v) for v in range(11))

#: Most speeds a sweep may have (a typo such as a step of 1e-9 would otherwise run for hours).
MAX_SWEEP_SPEEDS = 1_000_001


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "bicycle",
        help="the Whipple bicycle: canonical matrices, eigenvalues, weave and capsize speeds, simulation",
        description=(
            "Build the Whipple bicycle's URDF (Meijaard, Papadopoulos, Ruina & Schwab 2007; the benchmark "
            "bicycle of their Table 1 unless --params or --urdf), derive its dynamics with the general "
            "rolling engine, and print the linearization about upright straight running in Meijaard's "
            "canonical form M q'' + v C1 q' + (g K0 + v^2 K2) q = f with q = (roll, steer), the weave and "
            "capsize speeds, and the eigenvalues at 0, 1, ..., 10 m/s. With --simulate, run the nonlinear "
            "bicycle uncontrolled from upright straight running after a roll-rate kick instead. States are in "
            "Moore's coordinates (roll positive leaning right, steer positive steering right)."
        ),
        epilog=(
            "examples: wip-pin bicycle | wip-pin bicycle --plot eig.png --json eig.json | "
            "wip-pin bicycle --params bike.toml --speeds 2:8:0.001 | "
            "wip-pin bicycle --simulate --speed 4.6 --roll-rate0 0.5 --duration 5 --plot run.png --out run.npz "
            "&& wip-pin replay run.npz --html run.html"
        ),
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--params", metavar="FILE", help="bicycle parameters as TOML (Table 1 names: w, c, lam, ...)")
    source.add_argument("--urdf", metavar="FILE", help="a bicycle URDF written by wip_pin.bicycle.build_whipple_urdf")
    parser.add_argument(
        "--speeds",
        default="0:10:0.01",
        metavar="START:STOP:STEP",
        help="speed sweep [m/s] for the eigenvalues, the plot and the critical speeds (default 0:10:0.01)",
    )
    parser.add_argument(
        "--plot",
        metavar="FILE",
        help="write the eigenvalues against speed (Fig. 3 style), or with --simulate the run's roll and steer rates "
        "against time (Fig. 4 style); PNG or SVG by suffix",
    )
    parser.add_argument("--json", metavar="FILE", help="write the results as JSON ('-' for standard output)")
    parser.add_argument("--write-params", metavar="FILE", help="also write the parameters used as TOML")
    parser.add_argument("--write-urdf", metavar="FILE", help="also write the bicycle's URDF")
    run_group = parser.add_argument_group("simulation (--simulate)")
    run_group.add_argument("--simulate", action="store_true", help="run the nonlinear bicycle instead")
    run_group.add_argument("--speed", type=float, default=5.0, help="forward speed v [m/s] (default 5)")
    run_group.add_argument("--roll-rate0", type=float, default=0.5, help="initial roll rate [rad/s] (default 0.5)")
    run_group.add_argument("--duration", type=float, default=10.0, help="length of the run [s] (default 10)")
    run_group.add_argument("--dt", type=float, default=0.01, help="output interval [s] (default 0.01)")
    run_group.add_argument("--out", metavar="FILE", help="write the run as .npz (replay with 'wip-pin replay')")
    parser.set_defaults(func=run)


def parse_speeds(text: str) -> np.ndarray:
    """Speeds [m/s] of ``START:STOP:STEP`` (STOP included when on the grid).

    Raises:
        StateError: Unless three finite numbers with START >= 0, STOP > START, STEP > 0.
    """
    expected = "START:STOP:STEP with finite numbers, 0 <= START < STOP and STEP > 0 (for example 0:10:0.01)"
    parts = text.split(":")
    try:
        start, stop, step = (float(p) for p in parts)
    except ValueError:
        raise StateError("--speeds", text, expected) from None
    if not all(math.isfinite(x) for x in (start, stop, step)) or start < 0.0 or stop <= start or step <= 0.0:
        raise StateError("--speeds", text, expected)
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    if count > MAX_SWEEP_SPEEDS:
        raise StateError("--speeds", text, f"at most {MAX_SWEEP_SPEEDS} speeds (a larger STEP)")
    return start + step * np.arange(count)


def _load(args: argparse.Namespace):
    from wip_pin.bicycle import WhippleParameters, load_whipple, load_whipple_parameters

    if args.params:
        return load_whipple(load_whipple_parameters(args.params))
    if args.urdf:
        return load_whipple(Path(args.urdf))
    return load_whipple(WhippleParameters.benchmark())


def _format_complex(value: complex) -> str:
    if value.imag == 0.0:
        return f"{value.real:+.6f}"
    return f"{value.real:+.6f}{value.imag:+.6f}i"


def _matrix_rows(name: str, matrix: np.ndarray) -> list[str]:
    return [
        f"  {name:<3}" + "  ".join(f"{x:+.14e}" for x in matrix[0]),
        "     " + "  ".join(f"{x:+.14e}" for x in matrix[1]),
    ]


def _run_benchmark(args: argparse.Namespace, bike) -> int:
    from wip_pin.bicycle import compute_canonical_matrices, compute_critical_speeds
    from wip_pin.bicycle.benchmark import compute_double_root_speed
    from wip_pin.bicycle.plot import eigenvalue_sweep, write_eigenvalue_plot

    speeds = parse_speeds(args.speeds)
    print("linearizing the rolling engine's dynamics about upright straight running...", file=sys.stderr)
    matrices = compute_canonical_matrices(bike)
    critical = compute_critical_speeds(matrices, float(speeds[0]), float(speeds[-1]))
    double_root = compute_double_root_speed(matrices, float(speeds[0]), float(speeds[-1]))
    values = eigenvalue_sweep(matrices, speeds)
    if not np.all(np.isfinite(values)):
        raise StateError("eigenvalues", "non-finite", "finite eigenvalues (the model is degenerate)")
    lines = ["Whipple bicycle, canonical form M q'' + v C1 q' + (g K0 + v^2 K2) q = f, q = (roll, steer):"]
    for name in ("M", "C1", "K0", "K2"):
        lines += _matrix_rows(name, getattr(matrices, name))
    weave = "none in range" if critical.weave is None else f"{critical.weave:.14f} m/s"
    capsize = "none in range" if critical.capsize is None else f"{critical.capsize:.14f} m/s"
    lines += [f"weave speed   {weave}", f"capsize speed {capsize}"]
    if double_root is not None:
        lines.append(f"weave pair appears (double root) at {double_root:.14f} m/s")
    band = critical.self_stable
    lines.append("self-stable   " + (f"{band[0]:.6f} < v < {band[1]:.6f} m/s" if band else "nowhere in range"))
    lines.append("eigenvalues [1/s]:")
    for speed in PRINTED_SPEEDS:
        if speeds[0] - 1e-12 <= speed <= speeds[-1] + 1e-12:
            eig = matrices.eigenvalues(speed)
            lines.append(f"  v = {speed:4.1f} m/s  " + "  ".join(_format_complex(x) for x in eig))
    print("\n".join(lines))
    if args.plot:
        write_eigenvalue_plot(args.plot, speeds, values, critical)
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.json:
        document = {
            "parameters": bike.params.to_dict(),
            "weave_speed": critical.weave,
            "capsize_speed": critical.capsize,
            "self_stable": list(band) if band else None,
            "double_root_speed": double_root,
            "M": matrices.M.tolist(),
            "C1": matrices.C1.tolist(),
            "K0": matrices.K0.tolist(),
            "K2": matrices.K2.tolist(),
            "eigenvalues": [
                {"speed": float(v), "values": [[float(x.real), float(x.imag)] for x in row]}
                for v, row in zip(speeds, values, strict=True)
            ],
        }
        text = json.dumps(document, indent=1) + "\n"
        if args.json == "-":
            sys.stdout.write(text)
        else:
            write_text_atomic(args.json, text)
            print(f"wrote {args.json}", file=sys.stderr)
    return 0


def _run_simulation(args: argparse.Namespace, bike) -> int:
    from wip_pin.bicycle.simulate import simulate_whipple

    for name in ("speed", "roll_rate0", "duration", "dt"):
        value = getattr(args, name)
        if not math.isfinite(value) or (name in ("duration", "dt") and value <= 0.0):
            option = "--" + name.replace("_", "-")
            raise StateError(option, value, "a finite number" + (" > 0 [s]" if name in ("duration", "dt") else ""))
    print(
        f"simulating {args.duration:g} s at {args.speed:g} m/s after a roll-rate kick of {args.roll_rate0:g} rad/s "
        "(adaptive DOP853, projected on the contact manifold every output step)...",
        file=sys.stderr,
    )
    run = simulate_whipple(bike, args.speed, args.roll_rate0, args.duration, args.dt)
    roll = run.roll
    first, last = float(np.max(np.abs(roll[: max(2, len(roll) // 5)]))), float(np.max(np.abs(roll[-len(roll) // 5 :])))
    print(
        f"final roll {roll[-1]:+.6f} rad, steer {run.steer[-1]:+.6f} rad; |roll| peak first fifth {first:.6f}, "
        f"last fifth {last:.6f} rad ({'decays' if last < first else 'grows'})"
    )
    print(
        f"energy drift {run.energy_drift:.3e} (relative), contact heights <= {np.max(np.abs(run.contact_heights)):.3e}"
        f" m, contact-point speeds <= {np.max(run.contact_speeds):.3e} m/s"
    )
    if args.out:
        run.save(args.out)
        print(f"wrote {args.out}", file=sys.stderr)
    if args.plot:
        from wip_pin.bicycle.plot import write_run_plot

        write_run_plot(args.plot, run.t, run.moore_u, run.speed)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def run(args: argparse.Namespace) -> int:
    targets = {"--plot": args.plot, "--json": args.json, "--write-params": args.write_params}
    targets.update({"--write-urdf": args.write_urdf, "--out": args.out})
    check_output_targets(args, targets)
    if args.plot:
        from wip_pin.bicycle.plot import check_plot_path

        check_plot_path(args.plot)
    if not args.simulate:
        parse_speeds(args.speeds)  # refuse a bad sweep before the (slower) model build
    bike = _load(args)
    if args.write_params:
        write_text_atomic(args.write_params, bike.params.to_toml())
    if args.write_urdf:
        write_text_atomic(args.write_urdf, bike.urdf)
    return _run_simulation(args, bike) if args.simulate else _run_benchmark(args, bike)
