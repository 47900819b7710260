"""The optional compiled evaluator of the reduced dynamics, ``wip_pin._reduced_kkt``, and when it is used.

``ReducedDynamics.accelerations`` (:mod:`wip_pin.dynamics`) is three
Pinocchio calls and a little numpy; through Python that is 2.0 pin.aba on
the WIP, of which the calls' argument conversions and the numpy around them
are a quarter. ``wip_pin/_reduced_kkt.cpp`` does the same steps in one call
(0.84 pin.aba) on the same ``pin.Model`` and ``pin.Data`` objects. It is
built by ``setup.py`` when the package is installed, against the pin wheel
of the build environment, and uses Pinocchio's Model and Data by memory
layout. So it is used only when all of these hold, and the Python evaluator
otherwise:

* the module was built (a compiler was there, the build did not fail);
* it was built against the running pinocchio's version, and that pinocchio
  is the PyPI wheel (its files lie under a ``cmeel.prefix``), whose
  binaries are the ones it was compiled against;
* ``WIP_PIN_PYTHON_KKT`` is not set to ``1`` (to compare both, or to rule
  the extension out);
* at binding, its result at a sample state equals the Python evaluator's
  to rounding (:data:`SELF_CHECK_TOLERANCE`).

:func:`compiled_status` says which, and why.

The same module holds the per-state Pinocchio loops of the paper check's
truth (:class:`wip_pin.paper.truth.Truth`: ``truth_batch`` for its
constructor, ``energies_batch`` for ``energies_at``), the same C++ functions
in the same order as the Python loops, hence the same floats; they are used
under the same conditions (:func:`truth_batches`), and ``Truth`` compares
their first state with its Python loop before taking their results.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from types import ModuleType

import numpy as np
import pinocchio as pin  # first: loads the libraries the extension links against

#: Environment variable that, set to ``1``, keeps the Python evaluator.
FORCE_PYTHON_VARIABLE = "WIP_PIN_PYTHON_KKT"

#: Largest relative difference between the compiled and the Python
#: evaluator at the binding's sample state [-]: the same operations in the
#: same order give identical floats (measured 0 on 20,000 states); anything
#: beyond rounding means the two do not compute the same thing.
SELF_CHECK_TOLERANCE = 1e-12

Accelerations = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def _load() -> tuple[ModuleType | None, str]:
    if os.environ.get(FORCE_PYTHON_VARIABLE) == "1":
        return None, f"{FORCE_PYTHON_VARIABLE}=1"
    try:
        from . import _reduced_kkt
    except ImportError as error:
        return None, f"not built ({error})"
    if _reduced_kkt.PINOCCHIO_VERSION != pin.__version__:
        return None, f"built against pinocchio {_reduced_kkt.PINOCCHIO_VERSION}, running {pin.__version__}"
    if "cmeel.prefix" not in os.path.abspath(pin.__file__):
        return None, f"pinocchio at {pin.__file__} is not the PyPI wheel it was built against"
    return _reduced_kkt, f"built against pinocchio {_reduced_kkt.PINOCCHIO_VERSION}, Eigen {_reduced_kkt.EIGEN_VERSION}"


_MODULE, _REASON = _load()


def compiled_status() -> tuple[bool, str]:
    """(whether the compiled evaluator can be used, why or why not)."""
    return _MODULE is not None, _REASON


def bind_compiled(
    model: pin.Model,
    data: pin.Data,
    S: np.ndarray,
    A: np.ndarray,
    wheel_slots: tuple[int, ...],
    nu_index: tuple[int, ...],
    velocity: np.ndarray,
) -> Accelerations | None:
    """The compiled ``accelerations(q, nu, tau)`` on these objects, or None where it is not to be used.

    It writes v = S nu into ``velocity`` (nv,) like the Python evaluator and
    keeps ``model``, ``data`` and ``velocity`` alive.
    """
    if _MODULE is None:
        return None
    return _MODULE.bind(model, data, S, A, wheel_slots, nu_index, velocity)


#: ``truth_batch(model, data, q, v, shifted, left, right, axle, M, h, g, potential, centers,
#: center_velocities, axle_velocity, stencil)`` (see wip_pin/_reduced_kkt.cpp).
TruthBatch = Callable[..., None]
#: ``energies_batch(model, data, q, v, kinetic, potential)``.
EnergiesBatch = Callable[..., None]


def truth_batches() -> tuple[TruthBatch, EnergiesBatch] | None:
    """The compiled loops of the paper check's truth, or None where they are not to be used.

    None too for a module built before they existed (an install not rebuilt).
    """
    if _MODULE is None:
        return None
    truth = getattr(_MODULE, "truth_batch", None)
    energies = getattr(_MODULE, "energies_batch", None)
    if truth is None or energies is None:
        return None
    return truth, energies


__all__ = ["FORCE_PYTHON_VARIABLE", "SELF_CHECK_TOLERANCE", "bind_compiled", "compiled_status", "truth_batches"]
