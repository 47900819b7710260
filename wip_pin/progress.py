"""A small progress bar on standard error, with no dependency.

On a terminal the bar redraws one line in place (carriage return); on a
pipe or a log file, where a carriage return would pile up, it writes a
plain line every :data:`LOG_STEP` of the work instead. By default it shows
only on a terminal; ``enabled=True`` forces it (``--progress``),
``enabled=False`` silences it.

Usage::

    with ProgressBar("simulate", total=duration, unit="s") as bar:
        for ...:
            bar.update(t)
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

#: Smallest time between two redraws on a terminal [s]: fast enough to look
#: live, slow enough that drawing costs nothing next to the work.
REDRAW_INTERVAL = 0.1

#: Fraction of the work between two lines when the stream is not a terminal [-].
LOG_STEP = 0.1

#: Characters of the bar itself.
BAR_WIDTH = 30


class ProgressBar:
    """Progress of one long task, written to a text stream (standard error by default).

    Args:
        label: What is being done (``simulate``), printed before the bar.
        total: Amount of work at completion (e.g. the simulated duration), > 0.
        unit: Unit of ``total`` for the text after the bar (``s``).
        stream: Where to write; default ``sys.stderr``.
        enabled: True to always show, False never, None (default) only when
            the stream is a terminal.
    """

    def __init__(
        self,
        label: str,
        total: float,
        unit: str = "",
        stream: TextIO | None = None,
        enabled: bool | None = None,
    ):
        self.label = label
        self.total = float(total) if total > 0 else 1.0
        self.unit = unit
        self.stream = sys.stderr if stream is None else stream
        is_tty = _is_terminal(self.stream)
        self.enabled = is_tty if enabled is None else bool(enabled)
        self.interactive = is_tty
        self._last_draw = -float("inf")
        self._next_log = LOG_STEP
        self._started = time.monotonic()
        self._done = 0.0
        self._closed = False

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def update(self, done: float) -> None:
        """Record that ``done`` (in units of ``total``) of the work is complete."""
        if not self.enabled or self._closed:
            return
        self._done = min(max(float(done), 0.0), self.total)
        fraction = self._done / self.total
        if self.interactive:
            now = time.monotonic()
            if now - self._last_draw >= REDRAW_INTERVAL:
                self._last_draw = now
                self._write("\r" + self._line(fraction))
        elif fraction >= self._next_log:
            while self._next_log <= fraction:
                self._next_log += LOG_STEP
            self._write(self._line(fraction) + "\n")

    def close(self) -> None:
        """Draw the final state and end the line (idempotent)."""
        if self._closed:
            return
        self._closed = True
        if not self.enabled:
            return
        if self.interactive:
            self._write("\r" + self._line(self._done / self.total) + "\n")

    def _line(self, fraction: float) -> str:
        filled = int(round(BAR_WIDTH * fraction))
        bar = "#" * filled + "." * (BAR_WIDTH - filled)
        elapsed = time.monotonic() - self._started
        unit = f" {self.unit}" if self.unit else ""
        return (
            f"{self.label} [{bar}] {100.0 * fraction:5.1f}% "
            f"({_amount(self._done, self.total)}/{_amount(self.total, self.total)}{unit}, {elapsed:.1f} s elapsed)"
        )

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):
            self.enabled = False  # a closed or broken stream never stops the work


def _amount(value: float, total: float) -> str:
    """A count as an integer when the total is a whole number (32768/100000 states), else 3 significant digits."""
    if float(total).is_integer():
        return str(int(value))
    return f"{value:.3g}"


def _is_terminal(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, OSError, ValueError):
        return False


__all__ = ["ProgressBar"]
