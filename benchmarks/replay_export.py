"""Benchmark of the standalone replay export (``wip_pin.viewer.export_html``).

Target (issue 5): 10 s of motion at 60 fps exports in at most 2 s to a file
of at most 2 MB. The motion is written in closed form (the robot rolling on
a circle at constant speed and pitch), so the benchmark needs no simulator.

Run: ``python benchmarks/replay_export.py [--repeat N]``. Prints the CPU, then
one row per case: frames, file size, and the export's wall time (best and
median of N runs; the first run, which also imports and warms caches, is
reported apart).
"""

from __future__ import annotations

import argparse
import math
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

import wip_pin
from wip_pin.constraints import compute_distribution_basis
from wip_pin.trajectory import Trajectory
from wip_pin.viewer import SceneOptions, export_html

#: Issue 5's targets for 10 s at 60 fps.
TARGET_SECONDS = 2.0
TARGET_MEGABYTES = 2.0
#: Sampling rate of the benchmark trajectories [Hz] (a simulator's output rate).
SAMPLE_RATE = 200.0


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as stream:
            for line in stream:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def circle_trajectory(params: wip_pin.WipParameters, duration: float, speed=0.8, yaw_rate=0.6, alpha=0.1):
    """The robot rolling on a circle, sampled at SAMPLE_RATE (closed form, as in the tests)."""
    wip = wip_pin.load_wip(params)
    time_ = np.arange(round(duration * SAMPLE_RATE) + 1) / SAMPLE_RATE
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
    energy = np.full(n, wip_pin.compute_energy(wip, q[0], S @ nu[0]))
    return Trajectory(
        time=time_,
        q=q,
        q_paper=np.array([wip_pin.paper_configuration(wip.layout, qk) for qk in q]),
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


def measure(trajectory: Trajectory, fps: float, options: SceneOptions, repeat: int, directory: Path):
    path = directory / "replay.html"
    times = []
    for _ in range(repeat + 1):
        start = time.perf_counter()
        export_html(trajectory, path, fps=fps, options=options)
        times.append(time.perf_counter() - start)
    return path.stat().st_size / 1e6, times[0], min(times[1:]), statistics.median(times[1:])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed runs per case after the first (default 5)")
    args = parser.parse_args()
    print(f"CPU: {cpu_model()} ({platform.machine()}, Python {platform.python_version()})")
    print(f"target for 10 s at 60 fps: <= {TARGET_MEGABYTES:g} MB written in <= {TARGET_SECONDS:g} s\n")
    cases = [
        ("default robot, 10 s, 60 fps, all markers", wip_pin.WipParameters.default(), 10.0, 60.0, SceneOptions()),
        (
            "default robot, 10 s, 60 fps, robot only",
            wip_pin.WipParameters.default(),
            10.0,
            60.0,
            SceneOptions(trail=False, contacts=False, com=False, velocity=False),
        ),
        ("default robot, 10 s, 30 fps, all markers", wip_pin.WipParameters.default(), 10.0, 30.0, SceneOptions()),
        ("default robot, 60 s, 60 fps, all markers", wip_pin.WipParameters.default(), 60.0, 60.0, SceneOptions()),
    ]
    header = f"{'case':44s} {'frames':>7s} {'size MB':>8s} {'first s':>8s} {'best s':>7s} {'median s':>9s}  target"
    print(header)
    print("-" * len(header))
    failed = False
    with tempfile.TemporaryDirectory() as directory:
        for name, params, duration, fps, options in cases:
            trajectory = circle_trajectory(params, duration)
            size, first, best, median = measure(trajectory, fps, options, args.repeat, Path(directory))
            frames = math.floor(duration * fps) + 1
            verdict = ""
            if duration == 10.0 and fps == 60.0:
                ok = size <= TARGET_MEGABYTES and median <= TARGET_SECONDS
                failed |= not ok
                verdict = "ok" if ok else "MISSED"
            print(f"{name:44s} {frames:7d} {size:8.2f} {first:8.3f} {best:7.3f} {median:9.3f}  {verdict}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
