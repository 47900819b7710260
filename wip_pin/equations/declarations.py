r"""What a user's equation file claims: statements, each with components of additive terms.

Every declaration function (``identity``, ``accelerations``, ...) turns
the user's expressions into a :class:`Statement` registered with the file
being loaded, at the line of the call. A component is one scalar equation
``sum(lhs) = sum(rhs)`` (plus a truth term from Pinocchio for the
declarations that compare with one): its residual, units and diagnosis are
computed exactly as for a paper entry.
"""

from __future__ import annotations

import contextvars
import inspect
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from wip_pin.equations.expr import Const, Expr, Named, Sym, as_expr, dt, free_symbols, to_text
from wip_pin.equations.readings import FIELD_VALUES
from wip_pin.equations.symbols import RATES, SYMBOLS, TORQUE_DEPENDENT, unknown_symbol_message
from wip_pin.equations.terms import additive_terms
from wip_pin.exceptions import WipError

#: Where a statement is evaluated: at random states on D (the constraint
#: distribution, along the true motion), at random states with velocities
#: off D (TQ), or to first order about upright at rest.
DOMAINS = ("D", "TQ", "upright")


class DeclarationError(WipError, ValueError):
    """A declaration is malformed (wrong shape, unknown name...): reported for its statement."""


@dataclass
class Component:
    """One scalar equation of a statement: sum(lhs) [+ truth] = sum(rhs).

    Attributes:
        name: Component label (``""`` for a single one, ``M[0][1]``...).
        lhs, rhs: The user's additive terms on each side.
        truth: A function of the evaluation values giving Pinocchio's side
            (on the right-hand side), or None.
        truth_text: The truth side in words.
        minus_rest: Each term is compared minus its value at rest upright
            (a Lagrangian is defined up to a constant).
    """

    name: str
    lhs: list[Expr]
    rhs: list[Expr]
    truth: Callable | None = None
    truth_text: str = ""
    minus_rest: bool = False

    @property
    def terms(self) -> list[Expr]:
        """Every user term, left side then right side."""
        return self.lhs + self.rhs

    def symbols(self) -> set[str]:
        """Canonical names of the symbols the user's terms use."""
        out: set[str] = set()
        for t in self.terms:
            out |= free_symbols(t)
        return out


@dataclass
class Statement:
    """One claim of the user's file.

    Attributes:
        id: ``name`` given by the user, else ``kind@line``.
        kind: The declaration (``identity``, ``accelerations``...).
        line: Line of the declaration in the file.
        text: The claim as written (Python syntax, the user's names).
        domain: One of :data:`DOMAINS`.
        components: Its scalar equations.
        truth_fields: Reading fields the truth side depends on.
        has_inputs: The user's terms contain torques (decides the torque readings).
    """

    id: str
    kind: str
    line: int
    text: str
    domain: str
    components: list[Component]
    truth_fields: set[str] = field(default_factory=set)
    #: For a linear model: (state z, inputs u, A, B) as expressions, for the diagnosis.
    model: tuple | None = None
    #: The statement declares torque inputs even where its terms have none (a linear model's zero B).
    declares_inputs: bool = False

    @property
    def symbols(self) -> set[str]:
        """Canonical names of every symbol in its user terms."""
        out: set[str] = set()
        for c in self.components:
            out |= c.symbols()
        return out

    @property
    def has_inputs(self) -> bool:
        """Whether the user's terms contain the torques (or it declares them as its inputs)."""
        return self.declares_inputs or bool(self.symbols & {"tau1", "tau2"})


@dataclass
class StatementError:
    """A statement of the file that could not be used.

    Attributes:
        line: Its line in the file.
        category: ``syntax``, ``exception``, ``declaration``, ``unknown symbol``
            or ``evaluation``.
        message: One line.
        traceback: The user's frames of the traceback, or "".
        id: The statement's id when it was declared (an evaluation error).
    """

    line: int
    category: str
    message: str
    traceback: str = ""
    id: str = ""
    #: The text of its line in the file.
    source: str = ""


@dataclass
class FileCollector:
    """The statements and errors of one equation file, in the order of the file."""

    path: str
    statements: list[Statement] = field(default_factory=list)
    errors: list[StatementError] = field(default_factory=list)
    conventions: dict[str, str] = field(default_factory=dict)
    conventions_line: int | None = None
    current_line: int = 0

    def line_of_call(self) -> int:
        """The first line of the top-level statement of the user's file that is running.

        A declaration made by a helper function of the file is reported at the
        helper's call, which tells two calls apart; outside a loaded file (an
        interactive session), the line of the innermost caller.
        """
        if self.current_line:
            return self.current_line
        frame = inspect.currentframe()
        caller = frame.f_back.f_back if frame is not None and frame.f_back is not None else None
        return caller.f_lineno if caller is not None else 0

    def add(self, kind: str, name: str | None, text: str, domain: str, components: list[Component], **extra) -> None:
        """Register a statement at the current line."""
        line = self.line_of_call()
        ident = name if name else f"{kind}@{line}"
        if name is not None and (not isinstance(name, str) or not name.strip()):
            raise DeclarationError(f"name={name!r}: a statement's name is a non-empty string")
        taken = {s.id for s in self.statements}
        if name is None:  # a helper function declaring from one line, called twice: number the repeats
            base, count = ident, 1
            while ident in taken:
                count += 1
                ident = f"{base}#{count}"
        elif ident in taken:
            raise DeclarationError(f"a statement named {ident!r} exists already: names are unique")
        if all(not c.terms and c.truth is None for c in components):
            raise DeclarationError("the statement is 0 = 0: there is nothing to check")
        self.statements.append(Statement(ident, kind, line, text, domain, components, **extra))


_DEFAULT = FileCollector("<interactive>")
_CURRENT: contextvars.ContextVar[FileCollector] = contextvars.ContextVar("equation_file", default=_DEFAULT)


def current_collector() -> FileCollector:
    """The collector of the file being loaded (or the interactive one)."""
    return _CURRENT.get()


def collecting(collector: FileCollector):
    """Make ``collector`` the current one; returns the token for :func:`stop_collecting`."""
    return _CURRENT.set(collector)


def stop_collecting(token) -> None:
    """Restore the collector that was current before :func:`collecting`."""
    _CURRENT.reset(token)


# -- helpers -------------------------------------------------------------------------------------


def _expr(value, what: str) -> Expr:
    try:
        return as_expr(value)
    except TypeError as exc:
        raise DeclarationError(f"{what}: {exc}") from None


def _component(name: str, lhs, rhs, **kwargs) -> Component:
    left = [t for t in additive_terms(_expr(lhs, "left-hand side")) if not _zero(t)]
    right = [t for t in additive_terms(_expr(rhs, "right-hand side")) if not _zero(t)]
    return Component(name, left, right, **kwargs)


def _zero(e: Expr) -> bool:
    return isinstance(e, Const) and e.value == 0.0


def _check_domain_symbols(components: list[Component], domain: str) -> None:
    for c in components:
        names = c.symbols()
        if domain == "TQ":
            bad = sorted(n for n in names if SYMBOLS[n].kind in ("acceleration", "momentum", "momentum_rate", "torque"))
            if bad:
                raise DeclarationError(
                    f"{', '.join(bad)} cannot appear in a statement on TQ (velocities off the constraints): use on='D'"
                )


# -- declarations ---------------------------------------------------------------------------------


def identity(lhs, rhs=0, *, name: str | None = None, linear: bool = False) -> None:
    """Claim ``lhs = rhs`` at random states on D, along the true motion (or to first order: ``linear=True``).

    Accelerations, momentum rates and v_dot take the values of the true
    motion under the sampled torques, so an equation of motion is an
    identity.
    """
    lhs_e, rhs_e = _expr(lhs, "left-hand side"), _expr(rhs, "right-hand side")
    component = _component("", lhs_e, rhs_e)
    text = f"{to_text(lhs_e)} = {to_text(rhs_e)}"
    current_collector().add(
        "linearized" if linear else "identity", name, text, "upright" if linear else "D", [component]
    )


def linearized(lhs, rhs=0, *, name: str | None = None) -> None:
    """Claim ``lhs = rhs`` to first order about upright at rest (see :func:`identity`)."""
    identity(lhs, rhs, name=name, linear=True)


_ACCELERATION_KEYS = tuple(n for n, info in SYMBOLS.items() if info.kind == "acceleration")


def accelerations(formulas: Mapping | None = None, *, name: str | None = None, linear: bool = False, **named) -> None:
    """Claim formulas for accelerations: ``accelerations(alpha_ddot=..., v_dot=...)`` or ``{psi.ddot: ...}``.

    Each formula is one statement (id ``name.key`` or ``accelerations.key@line``).
    """
    pairs: list[tuple[Expr, object, str]] = []
    for key, value in (formulas or {}).items():
        key_e = _expr(key, "acceleration")
        pairs.append((key_e, value, to_text(key_e)))
    for key, value in named.items():
        if key not in _ACCELERATION_KEYS:
            raise DeclarationError(f"accelerations: unknown {key!r}: expected one of {', '.join(_ACCELERATION_KEYS)}")
        pairs.append((Sym(key), value, key))
    if not pairs:
        raise DeclarationError("accelerations(): give at least one formula, e.g. alpha_ddot=...")
    for key_e, value, label in pairs:
        if not free_symbols(key_e) & TORQUE_DEPENDENT:
            raise DeclarationError(f"accelerations: {label} is not an acceleration")
        value_e = _expr(value, label)
        component = _component("", key_e, value_e)
        ident = f"{name}.{label}" if name else None
        text = f"{label} = {to_text(value_e)}"
        kind = "accelerations"
        current_collector().add(kind, ident, text, "upright" if linear else "D", [component])


def momenta(*, p1=None, p2=None, name: str | None = None) -> None:
    """Claim formulas for the nonholonomic momenta p1 (rolling) and p2 (turning)."""
    given = {k: v for k, v in (("p1", p1), ("p2", p2)) if v is not None}
    if not given:
        raise DeclarationError("momenta(): give p1=... and/or p2=...")
    for key, value in given.items():
        value_e = _expr(value, key)
        components = [_component("", Sym(key), value_e)]
        _check_domain_symbols(components, "D")
        ident = f"{name}.{key}" if name else None
        current_collector().add("momenta", ident, f"{key} = {to_text(value_e)}", "D", components)


def _domain_argument(on: str) -> str:
    if on not in ("TQ", "D"):
        raise DeclarationError(
            f"on={on!r}: expected 'TQ' (any velocity) or 'D' (velocities satisfying the constraints)"
        )
    return on


def kinetic_energy(T, *, on: str = "TQ", name: str | None = None) -> None:
    """Claim a kinetic energy: on TQ (the unconstrained T, any velocity) or on D (the constrained one)."""
    domain = _domain_argument(on)
    T_e = _expr(T, "kinetic energy")
    component = _component("", T_e, 0, truth=_true_kinetic(domain), truth_text=f"Pinocchio's T on {domain}")
    _check_domain_symbols([component], domain)
    current_collector().add("kinetic_energy", name, f"T = {to_text(T_e)}", domain, [component])


def lagrangian(L, *, on: str = "TQ", name: str | None = None) -> None:
    """Claim a Lagrangian T - V (compared up to its constant: both sides minus their value at rest upright)."""
    domain = _domain_argument(on)
    L_e = _expr(L, "Lagrangian")
    component = _component(
        "", L_e, 0, truth=_true_lagrangian(domain), truth_text=f"Pinocchio's T - V on {domain}", minus_rest=True
    )
    _check_domain_symbols([component], domain)
    current_collector().add("lagrangian", name, f"L = {to_text(L_e)}", domain, [component])


def _true_kinetic(domain: str):
    def truth(values):
        return values.true_kinetic_energy()

    return truth


def _true_lagrangian(domain: str):
    def truth(values):
        return values.true_lagrangian()

    return truth


def mass_matrix(M, speeds: Sequence, *, name: str | None = None) -> None:
    """Claim a mass matrix in the given speeds: T = 1/2 u^T M u.

    Three speeds (independent on D, e.g. alpha_dot, v, theta_dot) claim the
    constrained mass matrix; six (e.g. the six coordinate rates) the
    unconstrained one. Each speed must be linear in the coordinate rates.
    """
    speeds_e = [_expr(s, f"speed {i}") for i, s in enumerate(_sequence(speeds, "speeds"))]
    n = len(speeds_e)
    if n not in (3, 6):
        raise DeclarationError(f"mass_matrix: {n} speeds given: expected 3 (on D) or 6 (on TQ)")
    rows = _matrix(M, "mass_matrix M")
    if len(rows) != n or any(len(row) != n for row in rows):
        raise DeclarationError(f"mass_matrix: M is {_shape(rows)}, expected {n} x {n} (one row and column per speed)")
    for s in speeds_e:
        bad = sorted(n_ for n_ in free_symbols(s) if SYMBOLS[n_].kind not in ("parameter", "coordinate", "rate"))
        if bad:
            raise DeclarationError(
                f"mass_matrix: speed {to_text(s)} contains {', '.join(bad)}: a speed is linear in the rates"
            )
    domain = "D" if n == 3 else "TQ"
    components = []
    for i in range(n):
        for j in range(n):
            truth = _true_mass_entry(speeds_e, i, j)
            components.append(
                _component(
                    f"M[{i}][{j}]", _expr(rows[i][j], f"M[{i}][{j}]"), 0, truth=truth, truth_text="Pinocchio's M"
                )
            )
    _check_domain_symbols(components, "TQ")
    text = "M = [" + "; ".join(", ".join(to_text(_expr(v, "M")) for v in row) for row in rows) + "]"
    text += " in speeds (" + ", ".join(to_text(s) for s in speeds_e) + ")"
    current_collector().add(
        "mass_matrix", name, text, domain, components, truth_fields={"wheel_angles", "pitch", "wheel1", "track"}
    )


def _true_mass_entry(speeds: list[Expr], i: int, j: int):
    def truth(values):
        return values.true_mass_matrix(speeds)[:, i, j]

    return truth


def constraints(*exprs, name: str | None = None) -> None:
    """Claim constraint equations: each expression (in the rates) vanishes for every velocity on D."""
    if not exprs:
        raise DeclarationError("constraints(): give one or more expressions that vanish on D")
    for k, e in enumerate(exprs):
        e_ = _expr(e, f"constraint {k + 1}")
        components = [_component("", e_, 0)]
        bad = sorted(n_ for n_ in free_symbols(e_) if SYMBOLS[n_].kind not in ("parameter", "coordinate", "rate"))
        if bad:
            raise DeclarationError(
                f"constraints: {to_text(e_)} contains {', '.join(bad)}: constraints are in q and q_dot"
            )
        ident = f"{name}.{k + 1}" if name else None
        current_collector().add("constraint", ident, f"{to_text(e_)} = 0", "D", components)


def linear_model(A, B, state: Sequence, inputs: Sequence | None = None, *, name: str | None = None) -> None:
    """Claim a linear state-space model d/dt z = A z + B u about upright at rest.

    Args:
        A: n x n matrix (numbers or expressions of the parameters).
        B: n x m matrix.
        state: The n state variables z (expressions of the coordinates and
            rates, e.g. ``[alpha, alpha_dot, v, theta_dot]``).
        inputs: The m inputs u (default ``[tau1, tau2]``).
        name: The statement's id in the report.
    """
    tau1, tau2 = Sym("tau1"), Sym("tau2")

    z = [_expr(s, f"state {i}") for i, s in enumerate(_sequence(state, "state"))]
    u = [
        _expr(s, f"input {i}")
        for i, s in enumerate(_sequence(inputs if inputs is not None else [tau1, tau2], "inputs"))
    ]
    n, m = len(z), len(u)
    A_rows, B_rows = _matrix(A, "linear_model A"), _matrix(B, "linear_model B")
    if len(A_rows) != n or any(len(row) != n for row in A_rows):
        raise DeclarationError(f"linear_model: A is {_shape(A_rows)}, expected {n} x {n} for {n} state variables")
    if len(B_rows) != n or any(len(row) != m for row in B_rows):
        raise DeclarationError(f"linear_model: B is {_shape(B_rows)}, expected {n} x {m} for {n} states and {m} inputs")
    for s in z:
        bad = sorted(n_ for n_ in free_symbols(s) if SYMBOLS[n_].kind in ("acceleration", "torque", "momentum_rate"))
        if bad:
            raise DeclarationError(f"linear_model: state {to_text(s)} contains {', '.join(bad)}")
    components = []
    for i in range(n):
        rhs_terms = []
        for j in range(n):
            entry = _expr(A_rows[i][j], f"A[{i}][{j}]")
            if not _zero(entry):
                rhs_terms.append(entry * z[j])
        for k in range(m):
            entry = _expr(B_rows[i][k], f"B[{i}][{k}]")
            if not _zero(entry):
                rhs_terms.append(entry * u[k])
        rhs = rhs_terms[0] if len(rhs_terms) == 1 else (sum(rhs_terms[1:], rhs_terms[0]) if rhs_terms else Const(0.0))
        components.append(_component(f"row {i} (d/dt {to_text(z[i])})", dt(z[i]), rhs))
    text = (
        "d/dt ["
        + ", ".join(to_text(s) for s in z)
        + "] = A z + B u, A = ["
        + "; ".join(", ".join(to_text(_expr(v, "A")) for v in row) for row in A_rows)
        + "], B = ["
        + "; ".join(", ".join(to_text(_expr(v, "B")) for v in row) for row in B_rows)
        + "], u = ["
        + ", ".join(to_text(s) for s in u)
        + "]"
    )
    A_e = [[_expr(v, "A") for v in row] for row in A_rows]
    B_e = [[_expr(v, "B") for v in row] for row in B_rows]
    inputs_torques = any(free_symbols(e) & {"tau1", "tau2"} for e in u)
    current_collector().add(
        "linear_model", name, text, "upright", components, model=(z, u, A_e, B_e), declares_inputs=inputs_torques
    )


def _shape(rows) -> str:
    return f"{len(rows)} x {'/'.join(sorted({str(len(r)) for r in rows})) if rows else 0}"


def _sequence(value, what: str) -> list:
    if isinstance(value, (Expr, str)) or not hasattr(value, "__len__"):
        raise DeclarationError(f"{what}: expected a list of expressions, got {type(value).__name__}")
    return list(value)


def _matrix(value, what: str) -> list[list]:
    if isinstance(value, np.ndarray):
        if value.ndim != 2:
            raise DeclarationError(f"{what}: a {value.ndim}-D array, expected a matrix (a list of rows)")
        return [list(row) for row in value]
    rows = _sequence(value, what)
    out = []
    for i, row in enumerate(rows):
        if isinstance(row, (Expr, int, float)) or not hasattr(row, "__len__"):
            raise DeclarationError(f"{what}: row {i} is not a list: expected a list of rows")
        out.append(list(row))
    return out


def conventions(**fields: str) -> None:
    """Fix conventions of the file: track, wheel_angles, torque, pitch, wheel1 (the others stay open).

    Values: track ``full``/``half``; wheel_angles ``absolute``/``relative``;
    torque ``reaction`` (the body takes the motors' reaction) or
    ``no-reaction``; pitch ``forward``/``backward``; wheel1 ``left``/``right``.
    """
    collector = current_collector()
    valid = {**FIELD_VALUES, "torque": ("reaction", "no-reaction")}
    for key, value in fields.items():
        if key not in valid:
            raise DeclarationError(f"conventions: unknown field {key!r}: expected one of {', '.join(valid)}")
        if value not in valid[key]:
            raise DeclarationError(f"conventions: {key}={value!r}: expected one of {', '.join(map(repr, valid[key]))}")
        collector.conventions[key] = value
    collector.conventions_line = collector.line_of_call()


def define(name: str, expr) -> Named:
    """A named combination, shown by its name in the report and kept as one term.

    Example: ``theta_w = define("theta", (phi1 + phi2) / 2)``.
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise DeclarationError(f"define({name!r}, ...): the name must be a Python identifier")
    return Named(name, _expr(expr, name))


def symbols(**mapping: str):
    """Give wip_pin's symbols the user's names (M for m_b, psi for alpha...), shown in the report.

    Example: ``M, L, psi = symbols(M="m_b", L="b", psi="alpha")``. Returns
    one symbol per keyword, in order (a single one when one is given).
    """
    out = []
    for display, canonical in mapping.items():
        if canonical not in SYMBOLS:
            raise DeclarationError(f"symbols: {display}={canonical!r}: {unknown_symbol_message(canonical)}")
        out.append(Sym(canonical, display))
    if not out:
        raise DeclarationError('symbols(): give the mapping, e.g. symbols(M="m_b")')
    return out[0] if len(out) == 1 else tuple(out)


#: The six coordinate rates, for a mass matrix on TQ (in order x_dot ... phi2_dot).
RATE_SYMBOLS = tuple(Sym(n) for n in RATES)
