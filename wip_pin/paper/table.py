r"""The check's terminal table: one row per entry, fitted to the terminal.

Columns: equation number | id | verdict | residual | holds under | diagnosis.
The last two are wrapped to the width given (the terminal's, which honours
``COLUMNS``); ``wide`` puts every row on one line, untruncated. A terminal too
narrow for the columns gets each entry as a block instead. The reason a robot
is not evaluable is stated once, under the table.
"""

from __future__ import annotations

import textwrap

from wip_pin.paper.check import CheckReport
from wip_pin.paper.notation import to_math
from wip_pin.paper.numbering import equation_number
from wip_pin.paper.report import holds_under_text, residual_text, summary_counts

HEADER = ("eq.", "id", "verdict", "residual", "holds under", "diagnosis")
#: The holds-under column wraps at this many characters [characters] (its longest phrases stay whole).
HOLDS_WIDTH = 24
#: Below this width of the diagnosis column the table is laid out as blocks [characters].
MIN_DIAGNOSIS_WIDTH = 24
GAP = "  "


def _number(entry_id: str) -> str:
    number = equation_number(entry_id).split(";")[0]
    return number if number.startswith("(") else "–"


def _rows(report: CheckReport) -> list[tuple[str, ...]]:
    rows: list[tuple[str, ...]] = []
    for r in report.results:
        diagnosis = to_math(r.not_evaluable if r.not_evaluable else r.entry.diagnosis)
        if r.corrected_holds is False:
            diagnosis = "CORRECTION FAILS (a bug of ours): " + diagnosis
        rows.append(
            (
                _number(r.entry.id),
                r.entry.id,
                r.verdict,
                residual_text(r.max_rel_residual),
                holds_under_text(r),
                diagnosis,
            )
        )
    return rows


def summary_line(report: CheckReport) -> str:
    """The one-line summary: how many hold and fail, as printed and corrected."""
    counts = summary_counts(report)
    return (
        f"{counts['holds']} hold, {counts['fails']} fail, {counts['not evaluable']} not evaluable (primary reading); "
        f"corrected forms: {counts['corrected holds']} hold, {counts['corrected fails']} fail. "
        f"{report.states} states, seed {report.seed}, {report.seconds:.2f} s."
    )


def _footer(report: CheckReport, width: int | None) -> list[str]:
    lines = [""]
    if report.not_evaluable_reason and summary_counts(report)["not evaluable"]:
        lines.append(f"Not evaluable: {report.not_evaluable_reason}.")
    lines.append(summary_line(report))
    if width is None:
        return lines
    return [""] + [wrapped for line in lines[1:] for wrapped in _wrap(line, width)]


def _wrap(text: str, width: int) -> list[str]:
    return textwrap.wrap(text, width=max(width, 1), break_long_words=False, break_on_hyphens=False) or [""]


def report_to_table(report: CheckReport, width: int | None = 100, wide: bool = False) -> str:
    """The terminal table.

    Args:
        report: The check's report.
        width: Terminal width [characters]; None (or ``wide``): no wrapping.
        wide: Every row on one line, untruncated.

    Returns:
        The table and the summary line, newline-terminated.
    """
    rows = _rows(report)
    fixed = [max(len(row[k]) for row in [HEADER, *rows]) for k in range(4)]
    lines: list[str] = []
    if wide or width is None:
        widths = [*fixed, max(len(row[4]) for row in [HEADER, *rows])]
        for i, row in enumerate([HEADER, *rows]):
            lines.append(GAP.join(row[k].ljust(widths[k]) for k in range(5)) + GAP + row[5])
            if i == 0:
                lines.append(GAP.join("-" * w for w in widths) + GAP + "-" * 9)
        return "\n".join([*lines, *_footer(report, None)]) + "\n"
    holds_width = min(HOLDS_WIDTH, max(len(row[4]) for row in [HEADER, *rows]))
    used = sum(fixed) + holds_width + 5 * len(GAP)
    diagnosis_width = width - used
    if diagnosis_width < MIN_DIAGNOSIS_WIDTH:
        return _blocks(report, rows, width)
    widths = [*fixed, holds_width]
    lines.append(GAP.join(HEADER[k].ljust(widths[k]) for k in range(5)) + GAP + HEADER[5])
    lines.append(GAP.join("-" * w for w in widths) + GAP + "-" * min(9, diagnosis_width))
    for row in rows:
        holds = _wrap(row[4], holds_width)
        diagnosis = _wrap(row[5], diagnosis_width)
        for k in range(max(len(holds), len(diagnosis))):
            cells = [row[j] if k == 0 else "" for j in range(4)]
            cells.append(holds[k] if k < len(holds) else "")
            text = diagnosis[k] if k < len(diagnosis) else ""
            line = GAP.join(cells[j].ljust(widths[j]) for j in range(5)) + GAP + text
            lines.append(line.rstrip())
    return "\n".join([*lines, *_footer(report, width)]) + "\n"


def _blocks(report: CheckReport, rows: list[tuple[str, ...]], width: int) -> str:
    """One block per entry, for a terminal too narrow for the columns."""
    lines: list[str] = []
    for number, entry_id, verdict, residual, holds, diagnosis in rows:
        lines += _wrap(f"{number} {entry_id}: {verdict}, residual {residual}", width)
        lines += textwrap.wrap(
            f"holds under: {holds}", width=max(width, 8), initial_indent="  ", subsequent_indent="    "
        )
        lines += textwrap.wrap(diagnosis, width=max(width, 8), initial_indent="  ", subsequent_indent="  ")
    return "\n".join([*lines, *_footer(report, width)]) + "\n"
