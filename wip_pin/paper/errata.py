r"""The errata document (``wip-pin check --markdown``): findings first, then every equation.

The document stands on its own: a findings summary ordered by consequence (a
reader who reads only that knows what to fix), the robot with symbols and
units, how to read the verdicts, a table of every entry by its typeset
equation number, and one section per entry with the printed and corrected
LaTeX. Diagnoses are shown in the paper's notation (:mod:`notation`).
"""

from __future__ import annotations

from wip_pin.paper import PAPER_TITLE
from wip_pin.paper.check import CheckReport, EntryResult
from wip_pin.paper.figures import ENTRY_FIGURES, upright_pitch_text
from wip_pin.paper.findings import FINDINGS, Finding
from wip_pin.paper.notation import to_math
from wip_pin.paper.numbering import equation_number, paper_section
from wip_pin.paper.printed.entry import SECTIONS
from wip_pin.paper.report import (
    RESIDUAL_DEFINITION,
    holds_under_text,
    residual_text,
    robot_description,
    summary_counts,
)
from wip_pin.paper.residuals import HOLDS_TOLERANCE
from wip_pin.paper.units import format_units_unicode
from wip_pin.version import __version__

_CONVENTIONS = """\
## How to read this report

**Coordinates.** q = (x, y, θ, α, φ₁, φ₂): (x, y) the axle midpoint on the ground, θ the heading
(counter-clockwise seen from above), α the pitch (α > 0 tilts the centre of mass forward), φ₁ the left wheel
(at +d/2 on the body's lateral axis), φ₂ the right wheel. A positive wheel rate rolls the wheel forward. The
motor torques τ₁, τ₂ act between the body and each wheel: positive drives the wheel forward, the body takes the
reaction. Case II uses φ = (φ₁ + φ₂)/2 and the body velocity ξ = (forward speed, lateral speed, θ̇, φ̇).

**Equation numbers** are those of the typeset paper, counted from its LaTeX; an equation in an unnumbered display
or in the text is placed after the last numbered one ("unnumbered, after (7)"). The LaTeX label, where the
paper has one, and wip_pin's id (for `wip-pin check --only`) follow as secondary keys.

**The truth** is Pinocchio's model of the robot (the URDF generated from the parameters): mass matrix,
bias forces, energies, contact kinematics. The rolling constraints are built from the wheel–ground contact
points, the equations of motion from the projection of Pinocchio's dynamics on the constraint distribution, and
the nonholonomic momenta, connection and curvature from Pinocchio's metric and constraint one-forms. No formula
from the paper is used on the truth side.

**Explicit** entries are written in the paper's robot symbols and are evaluated literally, with the paper's own
definitions of the symbols they use (I_θ, a₁–a₃, f, h, L_c…), so an error in a definition shows in every entry
that uses it; the diagnosis says where an entry fails only through a definition. **General** entries (curvature
formula, reduced Euler–Lagrange and momentum equations, the shape equation) are evaluated with every ingredient
from Pinocchio: they test the form of the equation.

**Typos** follow one rule: a printed form is evaluated as printed, so a typo that makes it say something else
(φ̇₂ − φ̇₂ for φ̇₂ − φ̇₁, cos θ for cos θ̄, (gh, q) for Φ(gh, q), ṗ₁ for ṗ₂) makes it fail, and the
correction fixes it. Only a spelling of a symbol that can mean nothing else is read as that symbol (I_Bz as
I_Bzz, I_B as I_Byy, m_B as m_b, m_w as m_W).

**Readings.** The paper mixes conventions, so each entry is evaluated under the twelve combinations of:
d read as the full track width or as half of it; wheel angles absolute (about the axle, from the heading
frame: φ_abs = α + φ_rel) or relative to the body (what the text says and the URDF joints measure); and
motor torques zero, random with the reaction on the body, or random without it. The *primary* reading is the
physical one: d the track width, absolute wheel angles, random torques with reaction where the printed
equation has torque symbols and zero torque where it has none. The verdict is for the primary reading. Where an
equation holds only with zero torque because both its sides then vanish, the report says so ("vacuous").

**Residual.** {residual}. An equation *holds* when this stays below {tolerance:g} at every sampled state.
Rounding gives 1e-16 to 1e-13; a wrong equation gives a number of order 1e-3 to 1 (small wheel terms
give the smaller values).

**Units.** The units of every printed additive term are measured, not declared: the check is rerun for a
physically similar robot with masses ×2, lengths ×3 or times ×5, and a term that scales by 2^a 3^b 5^c has
units kg^a m^b s^c. The units line of an entry lists each printed term, in the order of the printed
equation's terms, with its measured units; a term whose factor varies from state to state adds quantities of
different units ("mixed units").
"""

#: The robot's parameters: field -> (symbol, units).
PARAMETER_SYMBOLS = {
    "body_mass": ("m_b", "kg"),
    "com_distance": ("b (axle to body centre of mass)", "m"),
    "body_inertia": ("(I_Bxx, I_Byy, I_Bzz) (principal, at the body's centre of mass)", "kg m²"),
    "wheel_mass": ("m_W (each wheel)", "kg"),
    "wheel_radius": ("r", "m"),
    "wheel_inertia_axial": ("I_Wyy (each wheel, about its axle)", "kg m²"),
    "wheel_inertia_diametral": ("I_Wxx = I_Wzz (each wheel, about a diameter)", "kg m²"),
    "track_width": ("d (between the wheels' contact points)", "m"),
    "gravity": ("g", "m s⁻²"),
}


def _number_and_keys(r: EntryResult) -> str:
    e = r.entry
    keys = f"`{e.id}`" if not e.label or e.label == e.id else f"`{e.id}`, label `{e.label}`"
    return f"{equation_number(e.id)} [{keys}]"


def _finding_markdown(k: int, finding: Finding, report: CheckReport) -> list[str]:
    present = {r.entry.id: r for r in report.results}
    ids = [i for i in finding.entries + finding.holds_only_with_absolute_angles if i in present]
    if not ids:
        return []
    where = ", ".join(f"[{equation_number(i)}](#{_anchor(i)}) `{i}`" for i in ids)
    text = f"{k}. **{finding.title}.** {finding.fix}"
    if "shape_dynamics_eqn" in finding.entries and report.robot is not None:
        text += f" On this robot, {upright_pitch_text(report.robot)}."
    label = "Equations" if finding.entries else "Equations that hold only with absolute wheel angles"
    return [text, f"   {label}: {where}.", ""]


def _findings_markdown(report: CheckReport) -> list[str]:
    out = ["## Findings, most consequential first", ""]
    k = 0
    for finding in FINDINGS:
        lines = _finding_markdown(k + 1, finding, report)
        if lines:
            k += 1
            out += lines
    return out


def _parameters_table(report: CheckReport) -> str:
    source = robot_description(report.robot_source, report.robot)
    if report.robot is None:
        return f"Robot: {source} (not expressible as WipParameters: {report.not_evaluable_reason}).\n"
    lines = ["| parameter | symbol | value | units |", "|---|---|---|---|"]
    for name, value in report.robot.to_dict().items():
        symbol, units = PARAMETER_SYMBOLS[name]
        shown = ", ".join(f"{v:.12g}" for v in value) if isinstance(value, list) else f"{value:.12g}"
        lines.append(f"| `{name}` | {symbol} | {shown} | {units} |")
    return f"Robot: {source}.\n\n" + "\n".join(lines) + "\n"


def _units_text(result: EntryResult) -> str:
    if result.dimensionally_consistent is None:
        return "not measured"
    parts = []
    for u in result.units:
        terms = []
        labels = result.entry.term_labels.get(u.component, ())
        for k, t in enumerate(u.terms):
            shown = "mixed units" if t == "inconsistent" else ("vanishes" if t == "0" else format_units_unicode(t))
            flag = "" if t in (u.declared, "0") else " ✗"
            name = f"{labels[k]}" if k < len(labels) else f"term {k + 1}"
            terms.append(f"{name}: {shown}{flag}")
        label = f"{u.component}: " if u.component else ""
        parts.append(f"{label}{'; '.join(terms) or 'no printed terms'} (expected {format_units_unicode(u.declared)})")
    verdict = "consistent" if result.dimensionally_consistent else "**inconsistent**"
    return verdict + " — " + " | ".join(parts)


def report_to_markdown(report: CheckReport) -> str:
    """The errata document: findings, robot, conventions, then each printed equation with its correction."""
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
        *_findings_markdown(report),
        _parameters_table(report),
        _CONVENTIONS.format(residual=RESIDUAL_DEFINITION, tolerance=HOLDS_TOLERANCE),
        "## Summary table",
        "",
        "| equation | section | id | verdict | residual | holds under | diagnosis |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in report.results:
        diagnosis = to_math(r.not_evaluable or r.entry.diagnosis).replace("|", "\\|")
        out.append(
            f"| {equation_number(r.entry.id)} | {paper_section(r.entry.id)} | [`{r.entry.id}`](#{_anchor(r.entry.id)})"
            f" | {r.verdict} | {residual_text(r.max_rel_residual)} | {holds_under_text(r)} | {diagnosis} |"
        )
    out.append("")
    for section in SECTIONS:
        members = [r for r in report.results if r.entry.section == section]
        if not members:
            continue
        out += [f"## {section.replace(' x S^1', ' × S¹')}", ""]
        for r in members:
            out += _entry_markdown(r, report)
    return "\n".join(out) + "\n"


def _anchor(entry_id: str) -> str:
    return "entry-" + "".join(ch if ch.isalnum() else "-" for ch in entry_id.lower())


def _entry_markdown(r: EntryResult, report: CheckReport) -> list[str]:
    e = r.entry
    lines = [
        f'<a id="{_anchor(e.id)}"></a>',
        f"### {equation_number(e.id)} — {to_math(e.title)}",
        "",
        f"Section {paper_section(e.id)}; "
        + (f"label `{e.label}`; " if e.label else "unlabelled in the paper; ")
        + f"id `{e.id}`.",
        "",
    ]
    lines += ["Printed:", "", "$$", e.printed_latex, "$$", ""]
    if r.not_evaluable:
        lines += [f"**Not evaluable** for this robot: {r.not_evaluable}", ""]
        return lines
    lines.append(
        f"- **Verdict: {r.verdict}** under the primary reading ({r.primary.name}), max relative residual "
        f"{residual_text(r.max_rel_residual)}."
    )
    lines.append(f"- Holds under: {holds_under_text(r)}.")
    lines.append(f"- Diagnosis: {to_math(e.diagnosis)}.")
    figures = ENTRY_FIGURES.get(e.id)
    if figures is not None and report.robot is not None:
        lines.append(f"- Figures (this robot): {figures(report.robot)}.")
    lines.append(f"- Units: {_units_text(r)}.")
    lines.append(
        f"- Evaluation: {'explicit (the paper’s symbols)' if e.explicit else 'general form (Pinocchio ingredients)'}."
    )
    if e.notes:
        lines.append(f"- Notes: {to_math(e.notes)}")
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
            f"The corrected form {status} (max relative residual {residual_text(r.corrected_max_rel_residual)}"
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
            f"{residual_text(r.extended_max_rel_residual)}).",
            "",
        ]
    table = ["| track | wheel angles | torque | verdict | residual |", "|---|---|---|---|---|"]
    for reading in r.readings:
        table.append(
            f"| {reading.reading.track} | {reading.reading.wheel_angles} | {reading.reading.torque} | "
            f"{reading.verdict} | {residual_text(reading.max_rel_residual)} |"
        )
    lines += ["<details><summary>All readings</summary>", "", *table, "", "</details>", ""]
    return lines
