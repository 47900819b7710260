"""Benchmark of the standalone replay export (``wip_pin.viewer.export_html``).

Target (issue 5): 10 s of motion at 60 fps exports in at most 2 s to a file
of at most 2 MB. The motion is written in closed form (the robot rolling on
a circle at constant speed and pitch), so the benchmark needs no simulator.

Run: ``python benchmarks/replay_export.py [--repeat N]``. Prints the CPU, then
one row per case: frames, file size, and the export's wall time (best and
median of N runs; the first run, which also imports and warms caches, is
reported apart). The trajectory and the measurement are
``wip_pin.bench.suite.circle_trajectory`` and ``measure_export``, which
``wip-pin bench`` also runs (its replay rows are the first case here).
"""

from __future__ import annotations

import argparse
import math
import platform
import tempfile
from pathlib import Path

import wip_pin
from wip_pin.bench.suite import REPLAY_SIZE_TARGET as TARGET_MEGABYTES
from wip_pin.bench.suite import REPLAY_TIME_TARGET as TARGET_SECONDS
from wip_pin.bench.suite import circle_trajectory, measure_export
from wip_pin.bench.timing import cpu_model
from wip_pin.viewer import SceneOptions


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
            figures = measure_export(trajectory, fps, args.repeat, Path(directory), options)
            size, first, best, median = (figures[k] for k in ("megabytes", "first", "best", "median"))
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
