"""Benchmark rows of the general rolling engine: its reduced dynamics against ``pin.aba`` of the same model.

One row per robot (the rolling disc, TIAGo's base on a planar root, Upkie
on a free-flyer, the Whipple bicycle of :mod:`wip_pin.bicycle`):
:func:`wip_pin.engine.rolling.forward_dynamics` (A(q) and the exact drift at
every call, Pinocchio's KKT solve from data, the projection on D where A
loses rank; timed as "projection") and the numpy KKT solve with multipliers
(:func:`wip_pin.engine.rolling.kkt_forward_dynamics`, the second path), as
ratios against ``pin.aba`` timed in the same interleaved rounds.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from wip_pin.bench.rows import BenchRow, _us, _verdict
from wip_pin.bench.timing import compare_interleaved
from wip_pin.engine.rolling import (
    RollingModel,
    distribution_basis,
    forward_dynamics,
    kkt_forward_dynamics,
    load_rolling_model,
    project_to_manifold,
)
from wip_pin.engine.rolling.examples import load_tiago, load_upkie
from wip_pin.engine.rolling.model import starting_configuration
from wip_pin.exceptions import UrdfError

#: The engine's target for its reduced dynamics [x pin.aba of the same model].
ROLLING_DYNAMICS_TARGET = 3.0

#: The rolling disc of the tests (a thin uniform disc, the only link).
DISC_URDF = """<?xml version="1.0"?>
<robot name="rolling_disc">
  <link name="disc">
    <inertial><mass value="2.0"/><inertia ixx="0.125" ixy="0" ixz="0" iyy="0.125" iyz="0" izz="0.25"/></inertial>
    <collision><geometry><cylinder radius="0.5" length="0.001"/></geometry></collision>
  </link>
</robot>
"""


def rolling_robots() -> dict[str, RollingModel]:
    """The benchmarked robots, by name (Upkie only when upkie-description, a test extra, is installed)."""
    from wip_pin.bicycle import load_whipple  # the bench may import the bicycle; the engine may not

    robots = {"disc": load_rolling_model(DISC_URDF), "TIAGo": load_tiago()}
    try:
        robots["Upkie"] = load_upkie("free")
    except UrdfError:
        pass  # its row is absent from the table, as the package is from the machine
    robots["Whipple bicycle"] = load_whipple().rolling
    return robots


def _ordinary_state(rm: RollingModel, seed: int = 0):
    rng = np.random.default_rng(seed)
    data = rm.create_data()
    start = starting_configuration(rm.model, rm.wheels)
    q = project_to_manifold(rm, data, pin.integrate(rm.model, start, 0.2 * rng.normal(size=rm.model.nv)))
    v = distribution_basis(rm, data, q) @ rng.normal(size=rm.dimension_of_D)
    return q, v, rng.normal(size=rm.model.nv)


def _candidates(rm: RollingModel, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> dict[str, Callable[[], object]]:
    data = rm.create_data()
    pdata = rm.model.createData()

    def aba() -> object:
        return pin.aba(rm.model, pdata, q, v, tau)

    def projection() -> object:
        return forward_dynamics(rm, data, q, v, tau)

    def kkt() -> object:
        return kkt_forward_dynamics(rm, data, q, v, tau)

    return {"aba": aba, "projection": projection, "kkt": kkt}


def bench_rolling(quick: bool = False, robots: dict[str, RollingModel] | None = None) -> list:
    """One row per robot: the engine's reduced dynamics (projection) against pin.aba; the KKT solve in detail."""
    rows = []
    for name, rm in (robots or rolling_robots()).items():
        q, v, tau = _ordinary_state(rm)
        comparison = compare_interleaved(
            _candidates(rm, q, v, tau),
            rounds=3 if quick else 15,
            round_seconds=0.005 if quick else 0.04,
        )
        ratio = comparison.ratio("projection", "aba")
        rows.append(
            BenchRow(
                f"rolling: {name} (nv {rm.model.nv}, {len(rm.wheels)} wheels, rank {rm.rank}) reduced dynamics",
                ratio,
                "x pin.aba",
                f"<= {ROLLING_DYNAMICS_TARGET:g}",
                _verdict(ratio <= ROLLING_DYNAMICS_TARGET, quick),
                f"{_us(comparison['projection'].median)} vs pin.aba {_us(comparison['aba'].median)}; "
                f"KKT {comparison.ratio('kkt', 'aba'):.1f}x",
            )
        )
    return rows


__all__ = ["DISC_URDF", "ROLLING_DYNAMICS_TARGET", "bench_rolling", "rolling_robots"]
