"""The paper's equations, encoded as printed and as corrected, checked against Pinocchio.

Gajbhiye, Banavar & Delgado, "Symmetries in the wheeled inverted pendulum
mechanism". See :func:`run_check` and the README's errata section.
"""

from wip_pin.paper.check import CheckError, CheckReport, EntryResult, run_check
from wip_pin.paper.printed.entry import REGISTRY, Entry
from wip_pin.paper.readings import ALL_READINGS, Reading, primary_reading
from wip_pin.paper.residuals import HOLDS_TOLERANCE

PAPER_TITLE = 'S. Gajbhiye, R. N. Banavar, S. Delgado, "Symmetries in the wheeled inverted pendulum mechanism"'

__all__ = [
    "ALL_READINGS",
    "HOLDS_TOLERANCE",
    "PAPER_TITLE",
    "REGISTRY",
    "CheckError",
    "CheckReport",
    "Entry",
    "EntryResult",
    "Reading",
    "primary_reading",
    "run_check",
]
