r"""The check's report: a terminal table, the JSON document and the Markdown errata.

JSON schema (``schema_version`` 1)::

    {"paper": str, "schema_version": 1, "robot": {WipParameters fields} | null,
     "robot_source": str, "states": int, "seed": int, "holds_tolerance": 1e-9,
     "residual": str (the definition), "seconds": float,
     "not_evaluable_reason": str | null,
     "entries": [{
        "id": str, "label": str | null, "section": str, "title": str,
        "verdict": "holds" | "fails" | "not evaluable",      # primary reading
        "primary_reading": {"track", "wheel_angles", "torque"},
        "max_rel_residual": float | null,                    # primary reading
        "holds_under": [str],                                # "track/wheel_angles/torque"
        "readings": [{"track": "full"|"half", "wheel_angles": "absolute"|"relative",
                      "torque": "zero"|"random"|"random-no-reaction",
                      "verdict": "holds"|"fails", "max_rel_residual": float}],
        "diagnosis": str,
        "dimensionally_consistent": bool | null,             # null: not measured
        "term_units": [{"component": str, "declared": str, "terms": [str]}],
        "printed": str,                                      # LaTeX as printed
        "corrected": str | null,                             # LaTeX, when the printed form fails
        "corrected_max_rel_residual": float | null,
        "extended": str | null,                              # with inputs, when the printed form
        "extended_max_rel_residual": float | null,           # holds only without them
        "evaluation": "explicit" | "general",
        "notes": str, "not_evaluable": str | null}]}

Extra fields beyond the issue's schema are documented here and stable.
"""

from __future__ import annotations

import json
import math

from wip_pin.engine.coordinates import WHEEL_ANGLE_CONVENTIONS
from wip_pin.paper import PAPER_TITLE
from wip_pin.paper.check import CheckReport, EntryResult
from wip_pin.paper.entry import HOLDS_TOLERANCE, SECTIONS
from wip_pin.paper.readings import ALL_READINGS, TORQUE_READINGS, Reading
from wip_pin.version import __version__

SCHEMA_VERSION = 1

RESIDUAL_DEFINITION = (
    "per state and component: |sum of the additive terms| / max(sum of |terms|, S), S the equation's characteristic "
    "scale (its units evaluated with the robot's total mass, b and sqrt(b/g)); the maximum over states and components"
)


def _finite(value: float | None) -> float | None:
    if value is None:
        return None
    if not math.isfinite(value):
        raise ValueError("a non-finite residual cannot be reported")
    return float(value)


def _describe_product(chosen: set[Reading]) -> str | None:
    """Words for a set of readings that is a product of field values, else None."""
    values = {name: sorted({getattr(r, name) for r in chosen}) for name in ("track", "wheel_angles", "torque")}
    product = {Reading(t, w, q) for t in values["track"] for w in values["wheel_angles"] for q in values["torque"]}
    if product != chosen:
        return None
    words = []
    if len(values["track"]) == 1:
        words.append("d = " + ("track" if values["track"][0] == "full" else "half-track"))
    if len(values["wheel_angles"]) == 1:
        words.append(values["wheel_angles"][0] + " wheel angles")
    if len(values["torque"]) < len(TORQUE_READINGS):
        words.append("torque " + " or ".join(values["torque"]))
    return ", ".join(words) or "all"


def describe_readings(readings: list[Reading]) -> str:
    """A short description of a set of readings ("all", "absolute wheel angles", ..., "none")."""
    if not readings:
        return "none"
    chosen = set(readings)
    if chosen == set(ALL_READINGS):
        return "all"
    whole = _describe_product(chosen)
    if whole is not None:
        return whole
    parts = []
    for convention in WHEEL_ANGLE_CONVENTIONS:
        subset = {r for r in chosen if r.wheel_angles == convention}
        if subset:
            words = _describe_product(subset)
            if words is None:
                return f"{len(chosen)} of {len(ALL_READINGS)} readings (see the JSON report)"
            parts.append(words if convention in words else f"{convention} wheel angles, {words}")
    return "; ".join(parts)


def entry_to_dict(result: EntryResult) -> dict:
    """One entry of the JSON report."""
    e = result.entry
    return {
        "id": e.id,
        "label": e.label,
        "section": e.section,
        "title": e.title,
        "verdict": result.verdict,
        "primary_reading": result.primary.as_dict(),
        "max_rel_residual": _finite(result.max_rel_residual),
        "holds_under": [r.name for r in result.holds_under],
        "readings": [
            {**r.reading.as_dict(), "verdict": r.verdict, "max_rel_residual": _finite(r.max_rel_residual)}
            for r in result.readings
        ],
        "diagnosis": e.diagnosis,
        "dimensionally_consistent": result.dimensionally_consistent,
        "term_units": [{"component": u.component, "declared": u.declared, "terms": u.terms} for u in result.units],
        "printed": e.printed_latex,
        "corrected": e.corrected_latex,
        "corrected_max_rel_residual": _finite(result.corrected_max_rel_residual),
        "extended": e.extended_latex,
        "extended_max_rel_residual": _finite(result.extended_max_rel_residual),
        "evaluation": "explicit" if e.explicit else "general",
        "notes": e.notes,
        "not_evaluable": result.not_evaluable,
    }


def report_to_dict(report: CheckReport) -> dict:
    """The whole JSON document (see the module docstring)."""
    return {
        "paper": PAPER_TITLE,
        "schema_version": SCHEMA_VERSION,
        "wip_pin_version": __version__,
        "robot": report.robot.to_dict() if report.robot is not None else None,
        "robot_source": report.robot_source,
        "states": report.states,
        "seed": report.seed,
        "holds_tolerance": HOLDS_TOLERANCE,
        "residual": RESIDUAL_DEFINITION,
        "seconds": report.seconds,
        "not_evaluable_reason": report.not_evaluable_reason,
        "entries": [entry_to_dict(r) for r in report.results],
    }


def report_to_json(report: CheckReport) -> str:
    """The JSON document as text (NaN is refused)."""
    return json.dumps(report_to_dict(report), indent=2, allow_nan=False) + "\n"


def _residual_text(value: float | None) -> str:
    return "-" if value is None else f"{value:.1e}"


def summary_counts(report: CheckReport) -> dict[str, int]:
    """How many entries hold, fail, are not evaluable; corrections that hold or fail."""
    counts = {"holds": 0, "fails": 0, "not evaluable": 0, "corrected holds": 0, "corrected fails": 0}
    for r in report.results:
        counts[r.verdict] += 1
        if r.entry.has_correction and r.corrected_holds is not None:
            counts["corrected holds" if r.corrected_holds else "corrected fails"] += 1
    return counts


def report_to_table(report: CheckReport) -> str:
    """The terminal table: id | verdict | residual | holds under | diagnosis."""
    rows = [("id", "verdict", "residual", "holds under", "diagnosis")]
    for r in report.results:
        diagnosis = r.not_evaluable if r.not_evaluable else r.entry.diagnosis
        if r.corrected_holds is False:
            diagnosis = "CORRECTION FAILS (a bug of ours): " + diagnosis
        rows.append(
            (r.entry.id, r.verdict, _residual_text(r.max_rel_residual), describe_readings(r.holds_under), diagnosis)
        )
    widths = [max(len(row[k]) for row in rows) for k in range(4)]
    lines = []
    for i, row in enumerate(rows):
        lines.append("  ".join(row[k].ljust(widths[k]) for k in range(4)) + "  " + row[4])
        if i == 0:
            lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 9)
    counts = summary_counts(report)
    lines.append("")
    lines.append(
        f"{counts['holds']} hold, {counts['fails']} fail, {counts['not evaluable']} not evaluable (primary reading); "
        f"corrected forms: {counts['corrected holds']} hold, {counts['corrected fails']} fail. "
        f"{report.states} states, seed {report.seed}, {report.seconds:.2f} s."
    )
    return "\n".join(lines) + "\n"


_CONVENTIONS = """\
## How to read this report

**Coordinates.** q = (x, y, θ, α, φ1, φ2): (x, y) the axle midpoint on the ground, θ the heading
(counter-clockwise seen from above), α the pitch (α > 0 tilts the centre of mass forward), φ1 the left wheel
(at +d/2 on the body's lateral axis), φ2 the right wheel. A positive wheel rate rolls the wheel forward. The
motor torques τ1, τ2 act between the body and each wheel: positive drives the wheel forward, the body takes the
reaction. Case II uses φ = (φ1 + φ2)/2 and the body velocity ξ = (forward speed, lateral speed, θ̇, φ̇).

**The truth** is Pinocchio's model of the robot (the URDF generated from the parameters): mass matrix,
bias forces, energies, contact kinematics. The rolling constraints are built from the wheel–ground contact
points, the equations of motion from the projection of Pinocchio's dynamics on the constraint distribution, and
the nonholonomic momenta, connection and curvature from Pinocchio's metric and constraint one-forms. No formula
from the paper is used on the truth side.

**Explicit** entries are written in the paper's robot symbols and are evaluated literally (typos included),
with the paper's own definitions of the symbols they use (I_θ, a1–a3, f, h, L_c…), so an error in a
definition shows in every entry that uses it; the diagnosis says where an entry fails only through a
definition. **General** entries (curvature formula, reduced Euler–Lagrange and momentum equations, the
shape equation) are evaluated with every ingredient from Pinocchio: they test the form of the equation.

**Readings.** The paper mixes conventions, so each entry is evaluated under the twelve combinations of:
d read as the full track width or as half of it; wheel angles absolute (about the axle, from the heading
frame: φ_abs = α + φ_rel) or relative to the body (what the text says and the URDF joints measure); and
motor torques zero, random with the reaction on the body, or random without it. The *primary* reading is the
physical one: d the track width, absolute wheel angles, random torques with reaction where the printed
equation has torque symbols and zero torque where it has none. The verdict is for the primary reading.

**Residual.** {residual}. An equation *holds* when this stays below {tolerance:g} at every sampled state.
Rounding gives 1e-16 to 1e-13; a wrong equation gives a number of order 1e-3 to 1 (small wheel terms
give the smaller values).

**Units.** The units of every printed additive term are measured, not declared: the check is rerun for a
physically similar robot with masses ×2, lengths ×3 or times ×5, and a term that scales by 2^a 3^b 5^c has
units kg^a m^b s^c. A term whose factor varies from state to state mixes units ("inconsistent").
"""


def _parameters_table(report: CheckReport) -> str:
    if report.robot is None:
        return f"Robot: `{report.robot_source}` (not expressible as WipParameters: {report.not_evaluable_reason}).\n"
    lines = ["| parameter | value |", "|---|---|"]
    for name, value in report.robot.to_dict().items():
        lines.append(f"| `{name}` | {value} |")
    return "Robot: `" + report.robot_source + "`\n\n" + "\n".join(lines) + "\n"


def _units_text(result: EntryResult) -> str:
    if result.dimensionally_consistent is None:
        return "not measured"
    parts = []
    for u in result.units:
        terms = ", ".join(f"`{t}`" for t in u.terms) or "no printed terms"
        label = f"{u.component}: " if u.component else ""
        flag = "" if u.consistent else " ✗"
        parts.append(f"{label}{terms} (expected `{u.declared}`){flag}")
    verdict = "consistent" if result.dimensionally_consistent else "**inconsistent**"
    return verdict + " — " + "; ".join(parts)


def report_to_markdown(report: CheckReport) -> str:
    """The errata document: conventions, then each printed equation with verdict, readings and correction."""
    counts = summary_counts(report)
    out = [
        "# Errata: " + PAPER_TITLE,
        "",
        f"Generated by wip_pin {__version__} (`wip-pin check`) from {report.states} random states (seed "
        f"{report.seed}): α ∈ (−1.2, 1.2) rad, velocities and torques of order one.",
        "",
        f"**Summary:** {counts['holds']} equations hold and {counts['fails']} fail as printed "
        f"({counts['not evaluable']} not evaluable for this robot); {counts['corrected holds']} corrected forms "
        f"hold, {counts['corrected fails']} fail.",
        "",
        _parameters_table(report),
        _CONVENTIONS.format(residual=RESIDUAL_DEFINITION, tolerance=HOLDS_TOLERANCE),
        "## Summary table",
        "",
        "| id | verdict | residual | holds under | diagnosis |",
        "|---|---|---|---|---|",
    ]
    for r in report.results:
        diagnosis = (r.not_evaluable or r.entry.diagnosis).replace("|", "\\|")
        out.append(
            f"| [`{r.entry.id}`](#{_anchor(r.entry.id)}) | {r.verdict} | {_residual_text(r.max_rel_residual)} | "
            f"{describe_readings(r.holds_under)} | {diagnosis} |"
        )
    out.append("")
    for section in SECTIONS:
        members = [r for r in report.results if r.entry.section == section]
        if not members:
            continue
        out += [f"## {section}", ""]
        for r in members:
            out += _entry_markdown(r)
    return "\n".join(out) + "\n"


def _anchor(entry_id: str) -> str:
    return "entry-" + "".join(ch if ch.isalnum() else "-" for ch in entry_id.lower())


def _entry_markdown(r: EntryResult) -> list[str]:
    e = r.entry
    label = f" (`\\label{{{e.label}}}`)" if e.label else " (unlabelled in the paper)"
    lines = [f'<a id="{_anchor(e.id)}"></a>', f"### `{e.id}` — {e.title}{label}", ""]
    lines += ["Printed:", "", "$$", e.printed_latex, "$$", ""]
    if r.not_evaluable:
        lines += [f"**Not evaluable** for this robot: {r.not_evaluable}", ""]
        return lines
    lines.append(
        f"- **Verdict: {r.verdict}** under the primary reading ({r.primary.name}), max relative residual "
        f"{_residual_text(r.max_rel_residual)}."
    )
    lines.append(f"- Holds under: {describe_readings(r.holds_under)}.")
    lines.append(f"- Diagnosis: {e.diagnosis}.")
    lines.append(f"- Units: {_units_text(r)}.")
    lines.append(
        f"- Evaluation: {'explicit (the paper’s symbols)' if e.explicit else 'general form (Pinocchio ingredients)'}."
    )
    if e.notes:
        lines.append(f"- Notes: {e.notes}")
    lines.append("")
    if e.corrected_latex:
        status = "holds" if r.corrected_holds else "**FAILS**"
        lines += [
            "Corrected:",
            "",
            "$$",
            e.corrected_latex,
            "$$",
            "",
            f"The corrected form {status} (max relative residual {_residual_text(r.corrected_max_rel_residual)}"
            + (", also with random torques" if e.alternative_with_inputs else "")
            + ").",
            "",
        ]
    if e.extended_latex:
        status = "holds" if r.corrected_holds else "**FAILS**"
        lines += [
            "With the motor torques:",
            "",
            "$$",
            e.extended_latex,
            "$$",
            "",
            f"This form {status} with random torques (max relative residual "
            f"{_residual_text(r.extended_max_rel_residual)}).",
            "",
        ]
    table = ["| track | wheel angles | torque | verdict | residual |", "|---|---|---|---|---|"]
    for reading in r.readings:
        table.append(
            f"| {reading.reading.track} | {reading.reading.wheel_angles} | {reading.reading.torque} | "
            f"{reading.verdict} | {_residual_text(reading.max_rel_residual)} |"
        )
    lines += ["<details><summary>All readings</summary>", "", *table, "", "</details>", ""]
    return lines
