r"""Truth quantities that declare the reading fields they depend on.

Every quantity an entry reads (a symbol such as ``alpha`` or ``tau1``, or a
true quantity such as ``true_pdot``) is a function of a context registered
with :func:`quantity`, which names the reading fields (``track``,
``wheel_angles``, ``torque``) its value depends on. The declaration is
enforced where the quantity is computed: its function sees a reading that
holds only the declared fields (reading another raises
:class:`UndeclaredDependencyError`), and it may read only quantities whose
own fields are among them. A torque-dependent quantity declared without
``torque`` therefore raises instead of reusing a zero-torque value.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

#: The fields of a reading (see :mod:`wip_pin.paper.readings`).
READING_FIELDS = ("track", "wheel_angles", "torque")


class UndeclaredDependencyError(RuntimeError):
    """A quantity or an entry read a reading field it did not declare (a bug of ours, never a verdict)."""


@dataclass(frozen=True)
class Quantity:
    """One truth quantity: its name, the reading fields it depends on, and its function of a context."""

    name: str
    depends_on: frozenset[str]
    compute: Callable[[Any], Any]

    #: The declared fields in the order of :data:`READING_FIELDS` (the cache key's).
    ordered_fields: tuple[str, ...] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "ordered_fields", tuple(f for f in READING_FIELDS if f in self.depends_on))


#: Every quantity, by name (filled by the ``quantities_*`` modules of :mod:`wip_pin.paper.truth`).
QUANTITIES: dict[str, Quantity] = {}


def check_fields(fields, owner: str) -> frozenset[str]:
    """The fields as a set, after checking that each is a reading field."""
    unknown = sorted(set(fields) - set(READING_FIELDS))
    if unknown:
        raise ValueError(f"{owner}: unknown reading fields {unknown} (valid: {', '.join(READING_FIELDS)})")
    return frozenset(fields)


def quantity(*depends_on: str):
    """Register ``fn(ctx)`` as the quantity of its name, depending on the reading fields ``depends_on``."""

    def register(fn):
        name = fn.__name__
        if name in QUANTITIES:
            raise ValueError(f"duplicate truth quantity {name!r}")
        QUANTITIES[name] = Quantity(name, check_fields(depends_on, name), fn)
        return fn

    return register
