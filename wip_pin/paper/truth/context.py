r"""The quantities a printed equation sees, under one reading.

A :class:`Context` gives, as arrays over the sampled states, the paper's
symbols evaluated under a reading (parameters with d read as the full or
half track, coordinates and their rates with absolute or relative wheel
angles, the torques of the torque reading) next to the truth from
:class:`~wip_pin.paper.truth.pinocchio.Truth` expressed in the same
coordinates (names prefixed ``true_``). Every name is a registered
:func:`~wip_pin.paper.truth.quantity.quantity` that declares the reading
fields it depends on; the modules ``quantities_*`` define them.

Symbols (N-arrays unless noted):

* parameters (floats): ``m_b, m_W, b, r, d, I_Bxx, I_Byy, I_Bzz, I_Wyy,
  I_Wzz, g``;
* Case I coordinates: ``x, y, theta, alpha, phi1, phi2`` and ``*dot``,
  ``*ddot`` (the true motion through the sampled state);
* Case II: ``phi = (phi1 + phi2)/2`` (``phidot``, ``phiddot``), body
  velocity ``xi1..xi4`` = (forward, lateral, yaw rate, phidot);
* inputs: ``tau1, tau2`` (left, right motor torque);
* a velocity off the constraint (``*_f``: 6-D Case I) and one of the 5-D
  Case II space (``w_free``), for identities that hold on all of TQ.

A context built with a ``cache`` stores each value under its name and the
values of its declared fields, so that the contexts of the twelve readings of
one batch of states share what does not differ between them: that cache is
the paper check's only one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

from wip_pin.paper.readings import Reading
from wip_pin.paper.truth import quantities_energy as _energy  # noqa: F401  (registers its quantities)
from wip_pin.paper.truth import quantities_geometry as _geometry  # noqa: F401
from wip_pin.paper.truth import quantities_momentum as _momentum  # noqa: F401
from wip_pin.paper.truth import quantities_symbols as _symbols  # noqa: F401
from wip_pin.paper.truth import quantities_symmetry as _symmetry  # noqa: F401
from wip_pin.paper.truth.pinocchio import Truth
from wip_pin.paper.truth.quantity import QUANTITIES, READING_FIELDS, UndeclaredDependencyError, check_fields

#: A map of the paper's group action: ``action(x, y, theta, phi1, phi2, group, with_phi)`` -> the moved
#: (x, y, theta, phi1, phi2) (see ``quantities_symmetry``).
GroupAction = Callable[..., tuple]


class _PartialReading:
    """A reading of which only some fields may be read."""

    __slots__ = ("_fields", "_reading")

    def __init__(self, reading: Reading, fields: frozenset[str]):
        self._reading = reading
        self._fields = fields

    def __getattr__(self, name: str) -> Any:
        if name in READING_FIELDS and name not in self._fields:
            raise UndeclaredDependencyError(
                f"the reading's {name!r} was read where only {sorted(self._fields)} are declared"
            )
        return getattr(self._reading, name)


class Context:
    """Paper symbols and Pinocchio truth at the sampled states, for one reading.

    Args:
        truth: Pinocchio's quantities at the states.
        reading: The reading.
        cache: Where values are kept (shared by the contexts of one batch of
            states); None computes every value each time it is read.
        action: The group action the invariance quantities move the states
            with (the printed one; see ``quantities_symmetry``).
        fields: The reading fields this view may depend on (all by default).
        strict: Enforce the declarations (a view of an entry or a quantity
            sees only its declared fields). Without it every quantity sees the
            whole reading: the tests use that to check the declarations.
        for_entry: A view given to an entry: it reads quantities only, not
            the truth or the reading.
    """

    def __init__(
        self,
        truth: Truth,
        reading: Reading,
        cache: dict | None = None,
        action: GroupAction | None = None,
        fields=READING_FIELDS,
        strict: bool = True,
        for_entry: bool = False,
    ):
        self._truth = truth
        self._reading = reading
        self._cache = cache
        self._action = action
        self._fields = check_fields(fields, "context")
        self._strict = strict
        self._for_entry = for_entry
        #: Symbols replaced by :meth:`replacing`: ((name, tag, value), ...), innermost first.
        self._replaced: tuple = ()

    def _derive(self, reading=None, fields=None, for_entry=None, replaced=None) -> Context:
        """A context sharing this one's truth, cache and action, with the given changes."""
        derived = Context(
            self._truth,
            self._reading if reading is None else reading,
            self._cache,
            self._action,
            self._fields if fields is None else fields,
            self._strict,
            self._for_entry if for_entry is None else for_entry,
        )
        derived._replaced = self._replaced if replaced is None else replaced
        return derived

    @property
    def truth(self) -> Truth:
        """Pinocchio's quantities (for the quantities' functions; an entry reads quantities)."""
        if self._for_entry:
            raise UndeclaredDependencyError("an entry reads quantities of its context, not the truth itself")
        return self._truth

    @property
    def reading(self):
        """The reading, of which only the declared fields may be read."""
        if self._for_entry:
            raise UndeclaredDependencyError("an entry reads quantities of its context, not the reading itself")
        return _PartialReading(self._reading, self._fields if self._strict else frozenset(READING_FIELDS))

    @property
    def action(self) -> GroupAction:
        """The group action of the invariance quantities."""
        if self._action is None:
            raise UndeclaredDependencyError("this context was built without the group action")
        return self._action

    def view(self, fields, for_entry: bool = False) -> Context:
        """The same context restricted to the reading fields ``fields`` (those an entry declares)."""
        return self._derive(fields=check_fields(fields, "view"), for_entry=for_entry)

    def with_fields(self, **fields: str) -> Context:
        """This context under the reading with ``fields`` set: a quantity that fixes a field no longer depends on it."""
        return self._derive(
            reading=replace(self._reading, **fields), fields=self._fields | check_fields(fields, "view")
        )

    def replacing(self, name: str, value: Any, tag: tuple) -> Context:
        """This context with the symbol ``name`` replaced by ``value`` (a complex step, a shifted velocity).

        Only ``name`` changes: every other quantity is this context's. Shared
        expressions are computed again with the replaced symbol, and kept
        under ``tag``, which must say what ``value`` is relative to the
        symbol (the same tag always gives the same value in one batch).
        """
        return self._derive(replaced=(*self._replaced, (name, tag, value)))

    def evaluate_expression(self, fn: Callable, fields: frozenset[str], args: tuple) -> Any:
        """``fn(view, *args)`` of a printed expression that depends on the reading fields ``fields`` only.

        Kept in the cache like a quantity, under the expression's name, its
        arguments, the replaced symbols' tags and the values of ``fields``;
        ``fn`` sees a view restricted to ``fields``.
        """
        if self._strict and not fields <= self._fields:
            raise UndeclaredDependencyError(
                f"{fn.__qualname__} depends on {sorted(fields - self._fields)}, which its reader does not declare"
            )
        key = (
            fn.__module__,
            fn.__qualname__,
            args,
            tuple((name, tag) for name, tag, _ in self._replaced),
            *(getattr(self._reading, field) for field in READING_FIELDS if field in fields),
        )
        cache = self._cache
        if cache is not None and key in cache:
            return cache[key]
        visible = fields if self._strict else frozenset(READING_FIELDS)
        value = fn(self._derive(fields=visible, for_entry=True), *args)
        if cache is not None:
            cache[key] = value
        return value

    def __getattr__(self, name: str) -> Any:
        for replaced, _, value in reversed(self._replaced):
            if replaced == name:
                return value
        found = QUANTITIES.get(name)
        if found is None or name.startswith("__"):
            raise AttributeError(f"the paper check has no quantity {name!r}", name=name, obj=self)
        if self._strict and not found.depends_on <= self._fields:
            missing = sorted(found.depends_on - self._fields)
            raise UndeclaredDependencyError(
                f"{name!r} depends on {missing}, which its reader does not declare (it declares {sorted(self._fields)})"
            )
        reading = self._reading
        key = (name, *[getattr(reading, field) for field in found.ordered_fields]) if found.depends_on else name
        cache = self._cache
        if cache is not None and key in cache:
            return cache[key]
        fields = found.depends_on if self._strict else frozenset(READING_FIELDS)
        base = Context(self._truth, self._reading, cache, self._action, fields, self._strict)
        value = found.compute(base)  # from the truth: replaced symbols are not the quantities'
        if cache is not None:
            cache[key] = value
        return value
