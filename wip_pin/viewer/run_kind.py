"""Which kind of run a trajectory file holds, read without importing the viewer's heavy modules."""

from __future__ import annotations

from pathlib import Path

from wip_pin.exceptions import TrajectoryFileError
from wip_pin.simulation.trajectory import read_npz_arrays

#: Keys a rolling run file must hold.
ROLLING_RUN_KEYS = ("t", "q", "urdf", "root")


def is_rolling_run(path: str | Path) -> bool:
    """Whether ``path`` is an ``.npz`` holding a rolling run's keys (False for anything else, unreadable included).

    The file is read as every trajectory is (:func:`read_npz_arrays`: a regular file, sizes checked before
    anything is decompressed), so that a device, a FIFO or a zip bomb is refused here too.
    """
    try:
        arrays = read_npz_arrays(path)
    except TrajectoryFileError:
        return False
    return all(key in arrays for key in ROLLING_RUN_KEYS)


__all__ = ["ROLLING_RUN_KEYS", "is_rolling_run"]
