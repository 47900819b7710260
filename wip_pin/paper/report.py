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
from wip_pin.paper.notation import to_math
from wip_pin.paper.numbering import equation_number, paper_section
from wip_pin.paper.readings import ALL_READINGS, TORQUE_READINGS, Reading
from wip_pin.paper.residuals import HOLDS_TOLERANCE
from wip_pin.robot.parameters import WipParameters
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


def robot_description(robot_source: str, robot: WipParameters | None) -> str:
    """Where the robot came from, in words: a file, or parameters given in Python (the default robot named)."""
    if robot_source != "<WipParameters>":
        return f"`{robot_source}`"
    if robot == WipParameters.default():
        return "the default robot (`WipParameters.default()`, written by `wip-pin params`)"
    return "parameters given in Python (`WipParameters`)"


def holds_under_text(result: EntryResult) -> str:
    """The readings under which an entry holds, in words, flagged where holding says nothing (0 = 0)."""
    words = describe_readings(result.holds_under)
    zero_torque = {r for r in ALL_READINGS if r.torque == "zero"}
    if result.entry.vacuous_without_torque and set(result.holds_under) == zero_torque:
        return words + " (vacuous: with zero torque both sides vanish)"
    return words


def entry_to_dict(result: EntryResult) -> dict:
    """One entry of the JSON report."""
    e = result.entry
    return {
        "id": e.id,
        "label": e.label,
        "equation_number": equation_number(e.id),
        "paper_section": paper_section(e.id),
        "section": e.section,
        "title": e.title,
        "verdict": result.verdict,
        "primary_reading": result.primary.as_dict(),
        "max_rel_residual": _finite(result.max_rel_residual),
        "holds_under": [r.name for r in result.holds_under],
        "holds_vacuously_without_torque": e.vacuous_without_torque,
        "readings": [
            {**r.reading.as_dict(), "verdict": r.verdict, "max_rel_residual": _finite(r.max_rel_residual)}
            for r in result.readings
        ],
        "diagnosis": to_math(e.diagnosis),
        "dimensionally_consistent": result.dimensionally_consistent,
        "term_units": [{"component": u.component, "declared": u.declared, "terms": u.terms} for u in result.units],
        "printed": e.printed_latex,
        "corrected": e.corrected_latex,
        "corrected_max_rel_residual": _finite(result.corrected_max_rel_residual),
        "extended": e.extended_latex,
        "extended_max_rel_residual": _finite(result.extended_max_rel_residual),
        "evaluation": "explicit" if e.explicit else "general",
        "notes": to_math(e.notes),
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


def residual_text(value: float | None) -> str:
    """A residual as the reports print it (two digits), ``-`` for none."""
    return "-" if value is None else f"{value:.1e}"


def summary_counts(report: CheckReport) -> dict[str, int]:
    """How many entries hold, fail, are not evaluable; corrections that hold or fail."""
    counts = {"holds": 0, "fails": 0, "not evaluable": 0, "corrected holds": 0, "corrected fails": 0}
    for r in report.results:
        counts[r.verdict] += 1
        if r.entry.has_correction and r.corrected_holds is not None:
            counts["corrected holds" if r.corrected_holds else "corrected fails"] += 1
    return counts
