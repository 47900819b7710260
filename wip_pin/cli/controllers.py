"""Controllers named on the command line: ``lqr``, ``none``, or ``module:Class`` of one's own.

A class of one's own follows the ``Controller`` protocol of
:mod:`wip_pin.simulation.control` (README, "Custom controllers"): it is built
as ``Class(wip=..., torque_limit=..., reference=...)`` and has a ``name``, a
``torque(t, alpha, alpha_dot, forward_velocity, yaw_rate)`` on floats and a
``describe()``. The module is imported from the
working directory first, then from the installed packages.
"""

from __future__ import annotations

import dataclasses
import importlib
import sys
from pathlib import Path

from wip_pin.engine.model import WipModel
from wip_pin.exceptions import StateError
from wip_pin.simulation.control import Controller, LqrWeights, SpeedProfile

#: What a controller class must provide.
PROTOCOL = ("name", "torque", "describe")

#: The fields of the LQR's Bryson weights that --lqr-weight sets.
WEIGHT_FIELDS = tuple(f.name for f in dataclasses.fields(LqrWeights))


def is_custom(name: str | None) -> bool:
    """Whether a --controller value names a class of one's own (module:Class)."""
    return name is not None and ":" in name


def load_controller_class(spec: str) -> type:
    """The class ``module:Class``, or a one-line :class:`StateError` naming --controller."""
    module_name, _, class_name = spec.partition(":")
    expected = (
        "module:Class, a class with name, torque(t, alpha, alpha_dot, forward_velocity, yaw_rate) and describe() "
        "(see the README)"
    )
    if not module_name or not class_name:
        raise StateError("--controller", spec, expected)
    added = str(Path.cwd())
    sys.path.insert(0, added)
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise StateError("--controller", spec, f"{expected}; importing '{module_name}' failed: {exc}") from None
    except Exception as exc:  # an error inside the user's module: one line, not its traceback
        raise StateError(
            "--controller", spec, f"{expected}; '{module_name}' raised {type(exc).__name__}: {exc}"
        ) from None
    finally:
        if sys.path and sys.path[0] == added:
            sys.path.pop(0)
    cls = getattr(module, class_name, None)
    if not isinstance(cls, type):
        raise StateError("--controller", spec, f"{expected}; '{module_name}' has no class '{class_name}'")
    return cls


def build_custom_controller(spec: str, wip: WipModel, torque_limit: float, reference: SpeedProfile) -> Controller:
    """An instance of ``module:Class`` for this robot, limit and reference, checked against the protocol."""
    cls = load_controller_class(spec)
    try:
        controller = cls(wip=wip, torque_limit=torque_limit, reference=reference)
    except Exception as exc:
        raise StateError(
            "--controller",
            spec,
            f"a class built as {cls.__name__}(wip=..., torque_limit=..., reference=...); it raised "
            f"{type(exc).__name__}: {exc}",
        ) from None
    missing = [name for name in PROTOCOL if not hasattr(controller, name)]
    if missing:
        raise StateError(
            "--controller", spec, f"a controller with {', '.join(PROTOCOL)} (it lacks {', '.join(missing)})"
        )
    return controller


def parse_weights(items: list[str] | None) -> LqrWeights | None:
    """``["alpha=0.05", "yaw_rate=2"]`` -> :class:`LqrWeights` (the others at their defaults), or None."""
    if not items:
        return None
    values: dict[str, float] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip().replace("-", "_")
        if not sep or name not in WEIGHT_FIELDS:
            raise StateError("--lqr-weight", item, f"NAME=VALUE with NAME one of {', '.join(WEIGHT_FIELDS)}")
        try:
            values[name] = float(text)
        except ValueError:
            raise StateError("--lqr-weight", item, f"{name}=a number > 0") from None
    weights = LqrWeights(**values)
    for name in values:  # the same checks the design applies, with the option's name
        value = getattr(weights, name)
        if not (value > 0.0 and value != float("inf")):
            raise StateError("--lqr-weight", f"{name}={value:g}", "a finite number > 0")
    return weights
