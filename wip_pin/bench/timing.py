"""Wall-clock timing on a shared, noisy machine: interleaved rounds, medians, ratios.

Every figure of ``wip-pin bench`` is a ratio against a baseline timed in the
same process, because absolute times on a shared two-core machine move by
a factor of two from one minute to the next. :func:`compare_interleaved`
times the baseline and its candidates in alternating rounds (the order
rotates each round), so a slow spell hits all of them alike, and reports
per round the time of one call; the ratio of two medians, and the median of
the per-round ratios, are then stable to a few percent where the absolute
times are not.

Usage::

    timings = compare_interleaved({"aba": baseline, "ours": candidate}, number=2000, rounds=9)
    timings["ours"].median / timings["aba"].median
"""

from __future__ import annotations

import platform
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Timing:
    """Time of one call of a timed function, over the rounds of one measurement.

    Attributes:
        name: What was timed.
        rounds: Time of one call in each round [s] (each round averages
            ``number`` calls).
        number: Calls per round.
    """

    name: str
    rounds: tuple[float, ...]
    number: int

    @property
    def median(self) -> float:
        """Median over the rounds of the time of one call [s]."""
        return statistics.median(self.rounds)

    @property
    def minimum(self) -> float:
        """Best round's time of one call [s] (the least disturbed)."""
        return min(self.rounds)


@dataclass(frozen=True)
class Comparison:
    """Interleaved timings of a baseline and its candidates (see :func:`compare_interleaved`)."""

    timings: dict[str, Timing] = field(default_factory=dict)

    def __getitem__(self, name: str) -> Timing:
        return self.timings[name]

    def ratio(self, name: str, baseline: str) -> float:
        """Median over the rounds of time(name) / time(baseline) in the same round [-]."""
        pairs = zip(self.timings[name].rounds, self.timings[baseline].rounds, strict=True)
        return statistics.median(a / b for a, b in pairs)


def time_batch(fn: Callable[[], object], number: int) -> float:
    """Wall time of ``number`` calls of ``fn`` divided by ``number`` [s]."""
    clock = time.perf_counter
    start = clock()
    for _ in range(number):
        fn()
    return (clock() - start) / number


def calibrate(fn: Callable[[], object], round_seconds: float, limit: int = 1_000_000) -> int:
    """Number of calls of ``fn`` that take about ``round_seconds`` (at least 1, at most ``limit``)."""
    number = 1
    while True:
        elapsed = time_batch(fn, number) * number
        if elapsed >= 0.2 * round_seconds or number >= limit:
            break
        number *= 10
    per_call = max(elapsed / number, 1e-9)
    return max(1, min(limit, int(round_seconds / per_call)))


def compare_interleaved(
    candidates: dict[str, Callable[[], object]],
    number: int | None = None,
    rounds: int = 9,
    round_seconds: float = 0.02,
    warmup: int = 1,
) -> Comparison:
    """Time several functions in interleaved rounds.

    Args:
        candidates: Name to a function of no argument; the first is usually
            the baseline.
        number: Calls per round of each function; None calibrates it so that
            a round of the slowest lasts about ``round_seconds``.
        rounds: Timed rounds (the median is taken over them).
        round_seconds: Target length of one round when calibrating [s].
        warmup: Untimed rounds first (caches, lazy set-up).

    Returns:
        The :class:`Comparison`.
    """
    if number is None:
        number = min(calibrate(fn, round_seconds) for fn in candidates.values())
    names = list(candidates)
    for _ in range(warmup):
        for name in names:
            time_batch(candidates[name], number)
    times: dict[str, list[float]] = {name: [] for name in names}
    for k in range(rounds):
        order = names[k % len(names) :] + names[: k % len(names)]
        for name in order:
            times[name].append(time_batch(candidates[name], number))
    return Comparison({name: Timing(name, tuple(times[name]), number) for name in names})


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo, with the number of logical CPUs."""
    import os

    name = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as stream:
            for line in stream:
                if line.startswith("model name"):
                    name = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    name = name or platform.processor() or "unknown CPU"
    return f"{name}, {os.cpu_count()} logical CPUs"


__all__ = ["Comparison", "Timing", "calibrate", "compare_interleaved", "cpu_model", "time_batch"]
