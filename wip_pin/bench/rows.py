"""One row of the benchmark table, and how its figures are written."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class BenchRow:
    """One line of the benchmark table.

    Attributes:
        name: What was measured.
        value: The figure, in ``unit``.
        unit: ``x pin.aba``, ``states/s``, ``s``, ``MB``, ...
        target: The target as text (``<= 2``), or "" for a reported figure.
        verdict: ``PASS``, ``MISS``, ``smoke`` (a quick run: not the
            target's conditions) or ``-`` (no target).
        detail: The baseline and raw times the figure comes from.
    """

    name: str
    value: float
    unit: str
    target: str = ""
    verdict: str = "-"
    detail: str = ""


def _verdict(ok: bool, quick: bool) -> str:
    return "smoke" if quick else ("PASS" if ok else "MISS")


def _us(seconds: float) -> str:
    return f"{seconds * 1e6:.2f} us"
