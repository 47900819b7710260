r"""The report of an equations check: terminal table, JSON document and Markdown, as the paper check's.

JSON (``schema_version`` 1) follows the paper report's schema
(:mod:`wip_pin.paper.report`), ``entries`` being the file's statements::

    {"equations_file": str, "schema_version": 1, "wip_pin_version": str,
     "robot": {WipParameters fields}, "robot_source": str, "states": int,
     "seed": int, "holds_tolerance": 1e-9, "residual": str, "seconds": float,
     "conventions": {field: value},                # as declared by the file
     "common_readings": [str],                     # every holding statement holds under these
     "entries": [{
        "id": str, "line": int, "kind": str, "domain": "D" | "TQ" | "upright" | null,
        "verdict": "holds" | "fails" | "error",
        "printed": str | null,                     # the statement, Python syntax, the user's names
        "max_rel_residual": float | null,          # under best_reading
        "best_reading": {track, wheel_angles, torque, pitch, wheel1} | null,
        "holds_under": [str],                      # "track/wheel_angles/torque/pitch/wheel1"
        "readings": [{track, wheel_angles, torque, pitch, wheel1, "allowed": bool,
                      "verdict": "holds" | "fails", "max_rel_residual": float}],
        "diagnosis": str, "diagnosis_reading": {reading fields} | null,   # the reading it was made under
        "corrected": str | null, "corrected_max_rel_residual": float | null,
        "dimensionally_consistent": bool | null, "notes": str,   # constraints: whether they define D
        "term_units": [{"component": str, "declared": str, "terms": [str]}],   # declared: the units
                                                   # the component is measured in (the truth's, else most terms')
        "error": {"category": str, "message": str, "traceback": str} | null}]}
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from wip_pin.equations.check import EquationsReport, StatementResult
from wip_pin.equations.readings import ALL_EQUATION_READINGS, FIELDS, describe
from wip_pin.paper.report import robot_description
from wip_pin.paper.residuals import HOLDS_TOLERANCE
from wip_pin.version import __version__

SCHEMA_VERSION = 1

RESIDUAL_DEFINITION = (
    "per state and component: |sum of the additive terms| / max(sum of |terms|, S), S the component's "
    "characteristic scale (its measured units evaluated with the robot's total mass, max(b, r) and sqrt(b/g)); "
    "the maximum over states and components"
)

_TORQUED = [r for r in ALL_EQUATION_READINGS if r.torque != "zero"]


def _finite(value: float | None) -> float | None:
    if value is None:
        return None
    if not math.isfinite(value):
        raise ValueError("a non-finite residual cannot be reported")
    return float(value)


def _residual_text(value: float | None) -> str:
    return "-" if value is None else f"{value:.1e}"


def holds_under_text(result: StatementResult) -> str:
    """The readings under which a statement holds, in words."""
    if result.verdict == "error":
        return "-"
    return describe(result.holds_under, result.allowed)


def diagnosis_text(result: StatementResult) -> str:
    """One line: the error, why it fails, or why it holds."""
    if result.error is not None:
        return f"{result.error.category}: {result.error.message}"
    if result.verdict == "holds":
        if result.dimensionally_consistent is False:
            return "holds on this robot, but its terms' units differ (a number written for a parameter?)"
        return "holds"
    return result.diagnosis


def entry_to_dict(result: StatementResult) -> dict:
    """One statement of the JSON report."""
    s = result.statement
    error = result.error
    allowed = set(result.allowed)
    return {
        "id": result.id,
        "line": result.line,
        "kind": s.kind if s is not None else error.category,  # type: ignore[union-attr]
        "domain": s.domain if s is not None else None,
        "verdict": result.verdict,
        "printed": s.text if s is not None else None,
        "max_rel_residual": _finite(result.max_rel_residual),
        "best_reading": result.best_reading.as_dict() if result.best_reading is not None else None,
        "holds_under": [r.name for r in result.holds_under],
        "readings": [
            {
                **reading.as_dict(),
                "allowed": reading in allowed,
                "verdict": "holds" if value < HOLDS_TOLERANCE else "fails",
                "max_rel_residual": _finite(value),
            }
            for reading, value in result.readings.items()
        ]
        if error is None
        else [],
        "diagnosis": diagnosis_text(result),
        "diagnosis_reading": result.diagnosis_reading.as_dict() if result.diagnosis_reading is not None else None,
        "corrected": result.corrected,
        "corrected_max_rel_residual": _finite(result.corrected_max_rel_residual),
        "dimensionally_consistent": result.dimensionally_consistent,
        "term_units": [{"component": u.component, "declared": u.declared, "terms": u.terms} for u in result.units],
        "notes": result.notes,
        "error": None
        if error is None
        else {"category": error.category, "message": error.message, "traceback": error.traceback},
    }


def report_to_dict(report: EquationsReport) -> dict:
    """The whole JSON document (see the module docstring)."""
    return {
        "equations_file": report.path,
        "schema_version": SCHEMA_VERSION,
        "wip_pin_version": __version__,
        "robot": report.robot.to_dict(),
        "robot_source": report.robot_source,
        "states": report.states,
        "seed": report.seed,
        "holds_tolerance": HOLDS_TOLERANCE,
        "residual": RESIDUAL_DEFINITION,
        "seconds": report.seconds,
        "conventions": report.conventions,
        "common_readings": [r.name for r in report.common_readings()],
        "entries": [entry_to_dict(r) for r in report.results],
    }


def report_to_json(report: EquationsReport) -> str:
    """The JSON document as text (NaN is refused)."""
    return json.dumps(report_to_dict(report), indent=2, allow_nan=False) + "\n"


def summary_counts(report: EquationsReport) -> dict[str, int]:
    """How many statements hold, fail, could not be used; corrected forms found."""
    counts = {"holds": 0, "fails": 0, "error": 0, "corrected": 0}
    for r in report.results:
        counts[r.verdict] += 1
        if r.corrected is not None:
            counts["corrected"] += 1
    return counts


def summary_line(report: EquationsReport) -> str:
    """The last line of the table."""
    c = summary_counts(report)
    return (
        f"{c['holds']} hold, {c['fails']} fail, {c['error']} could not be checked; {c['corrected']} corrected forms "
        f"found. {report.states} states, seed {report.seed}, {report.seconds:.2f} s."
    )


def report_to_table(report: EquationsReport) -> str:
    """The terminal table (id | line | verdict | residual | holds under | diagnosis), then the errors in full."""
    rows = [("id", "line", "verdict", "residual", "holds under", "diagnosis")]
    for r in report.results:
        rows.append(
            (r.id, str(r.line), r.verdict, _residual_text(r.max_rel_residual), holds_under_text(r), diagnosis_text(r))
        )
    widths = [max(len(row[k]) for row in rows) for k in range(5)]
    lines = []
    for i, row in enumerate(rows):
        lines.append("  ".join(row[k].ljust(widths[k]) for k in range(5)) + "  " + row[5])
        if i == 0:
            lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 9)
    for r in report.results:
        if r.corrected:
            lines += ["", f"{r.id} (line {r.line}), corrected: {r.corrected}"]
    errors = [r for r in report.results if r.error is not None]
    if errors:
        lines += ["", "Statements that could not be checked:"]
    for r in errors:
        assert r.error is not None
        lines.append(f"{report.path}:{r.line}: {r.error.category}: {r.error.message}")
        if r.error.traceback:
            lines.append(r.error.traceback)
        elif r.error.source:
            lines.append("    " + r.error.source)
    lines += ["", _conventions_text(report), summary_line(report)]
    return "\n".join(lines) + "\n"


def _conventions_text(report: EquationsReport) -> str:
    declared = ", ".join(f"{k} = {v}" for k, v in report.conventions.items()) or "none (every reading tried)"
    holding = [r for r in report.results if r.verdict == "holds"]
    common = describe(report.common_readings(), _TORQUED) if holding else "-"
    return f"Conventions declared: {declared}. Every statement that holds holds under: {common}."


_HOW_TO_READ = """\
## How to read this report

Each statement of the file is checked against Pinocchio's model of the robot, with the paper check's
machinery (`wip-pin check`, docs/errata.md): the same random states, truth, residual and units.

**Domains.** A statement is evaluated at random states on D (velocities that satisfy the rolling
constraints; accelerations, momentum rates and v_dot those of the true motion under random motor torques),
on TQ (the same configurations with velocities off D: unconstrained energies and mass matrices), or, for
`linearized(...)` and `linear_model(...)`, to first order about upright at rest: every symbol is given its
first-order value along Pinocchio's exact linearization (a complex step, no finite difference), so a claim
valid only near upright is not tested at large tilts.

**Readings.** The conventions the file does not fix are tried in turn: d as the full track or half of it;
wheel angles absolute (φ_abs = α + φ_rel) or relative to the body; motor torques with their reaction on the
body or without (zero for a statement without torques); the pitch sign; which wheel is wheel 1. A statement
*holds* when, under one of the readings allowed, its residual stays below {tolerance:g} at every sampled state.

**Residual.** {residual}. Rounding gives 1e-16 to 1e-13.

**Units.** The units of every term are measured, not declared: the check is rerun for a similar robot with
masses ×2, lengths ×3 or times ×5, and a term that scales by 2^a 3^b 5^c has units kg^a m^b s^c.

**Diagnosis.** For a failing statement, the check looks for one change that makes it hold: a term with the
wrong sign, off by a factor, that does not belong, or a missing term (a number times a product of parameters).
A change is reported only when the changed equation holds on this robot and on a second, randomly
perturbed one; the corrected form is then printed and its residual given.
"""


def _parameters_table(report: EquationsReport) -> list[str]:
    lines = [f"Robot: {robot_description(report.robot_source, report.robot)}", "", "| parameter | value |", "|---|---|"]
    for name, value in report.robot.to_dict().items():
        lines.append(f"| `{name}` | {_decimal_text(value)} |")
    return lines + [""]


def _decimal_text(value: object) -> str:
    """A parameter as written in a TOML file: 15 significant digits, so that 0.00445 is not 0.004450000000000001."""
    if isinstance(value, float):
        return f"{value:.15g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_decimal_text(v) for v in value) + "]"
    return str(value)


def _anchor(ident: str) -> str:
    return "statement-" + "".join(ch if ch.isalnum() else "-" for ch in ident.lower())


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def report_to_markdown(report: EquationsReport) -> str:
    """The report as a Markdown document (deterministic: no timing)."""
    c = summary_counts(report)
    name = Path(report.path).name
    out = [
        f"# Equations check: `{name}`",
        "",
        f"Generated by wip_pin {__version__} (`wip-pin check --equations {report.path}`) from {report.states} "
        f"random states (seed {report.seed}).",
        "",
        f"**Summary:** {c['holds']} statements hold, {c['fails']} fail, {c['error']} could not be checked; "
        f"{c['corrected']} corrected forms found.",
        "",
        _conventions_text(report),
        "",
        *_parameters_table(report),
        _HOW_TO_READ.format(residual=RESIDUAL_DEFINITION, tolerance=HOLDS_TOLERANCE),
        "## Summary table",
        "",
        "| id | line | verdict | residual | holds under | diagnosis |",
        "|---|---|---|---|---|---|",
    ]
    for r in report.results:
        out.append(
            f"| [`{_cell(r.id)}`](#{_anchor(r.id)}) | {r.line} | {r.verdict} | {_residual_text(r.max_rel_residual)} | "
            f"{_cell(holds_under_text(r))} | {_cell(diagnosis_text(r))} |"
        )
    out += ["", "## Statements", ""]
    for r in report.results:
        out += _statement_markdown(report, r)
    return "\n".join(out).rstrip("\n") + "\n"


def _statement_markdown(report: EquationsReport, r: StatementResult) -> list[str]:
    lines = [f'<a id="{_anchor(r.id)}"></a>']
    s = r.statement
    if s is None or r.error is not None:
        kind = s.kind if s is not None else r.error.category  # type: ignore[union-attr]
        lines += [f"### `{r.id}` — line {r.line}, {kind}", ""]
        if s is not None:
            lines += ["```python", s.text, "```", ""]
        assert r.error is not None
        lines += [f"**Could not be checked** ({r.error.category}): {r.error.message}", ""]
        if r.error.traceback:
            lines += ["```", r.error.traceback, "```", ""]
        elif r.error.source and s is None:
            lines += ["```python", r.error.source, "```", ""]
        return lines
    domain = {"D": "on D", "TQ": "on TQ", "upright": "to first order about upright"}[s.domain]
    lines += [f"### `{r.id}` — line {r.line}, {s.kind} ({domain})", "", "```python", s.text, "```", ""]
    best = r.best_reading
    lines.append(
        f"- **Verdict: {r.verdict}**, max relative residual {_residual_text(r.max_rel_residual)}"
        + (f" (reading {best.name})." if best is not None else ".")
    )
    lines.append(f"- Holds under: {holds_under_text(r)}.")
    if r.verdict == "fails":
        under = r.diagnosis_reading.name if r.diagnosis_reading is not None else "-"
        lines.append(f"- Diagnosis (reading {under}): {r.diagnosis}.")
    units = []
    for u in r.units:
        label = f"{u.component}: " if u.component else ""
        flag = "" if u.consistent else " ✗"
        units.append(label + ", ".join(f"`{t}`" for t in u.terms) + f" (expected `{u.declared}`){flag}")
    consistent = r.dimensionally_consistent
    verdict = "not measured" if consistent is None else ("consistent" if consistent else "**inconsistent**")
    lines.append(f"- Units: {verdict} — " + "; ".join(units) + ".")
    if r.notes:
        lines.append(f"- Notes: {r.notes}.")
    lines.append("")
    if r.corrected:
        lines += [
            "Corrected:",
            "",
            "```python",
            r.corrected,
            "```",
            "",
            f"The corrected form holds (max relative residual {_residual_text(r.corrected_max_rel_residual)}), "
            "also on a second, perturbed robot.",
            "",
        ]
    relevant = [f for f in FIELDS if f in r.fields]
    if relevant:
        allowed = set(r.allowed)
        shown: dict[tuple, tuple[float, bool]] = {}
        for reading, value in r.readings.items():
            key = tuple(getattr(reading, f) for f in relevant)
            previous = shown.get(key)
            shown[key] = (value, (previous[1] if previous else False) or reading in allowed)
        table = ["| " + " | ".join(relevant) + " | allowed | verdict | residual |", "|" + "---|" * (len(relevant) + 3)]
        for key, (value, is_allowed) in shown.items():
            verdict = "holds" if value < HOLDS_TOLERANCE else "fails"
            table.append(
                "| " + " | ".join(key) + f" | {'yes' if is_allowed else 'no'} | {verdict} | {_residual_text(value)} |"
            )
        lines += ["<details><summary>Readings</summary>", "", *table, "", "</details>", ""]
    return lines
