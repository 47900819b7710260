"""Committed generated documents match what the code generates now."""

import re
from pathlib import Path

import wip_pin
from wip_pin.paper import run_check
from wip_pin.paper.errata import report_to_markdown

ROOT = Path(__file__).resolve().parents[1]
ROW = re.compile(
    r"^\| (?P<number>[^|]+) \| (?P<section>[^|]+) \| \[`(?P<id>[^`]+)`\]\(#[^)]*\) \| (?P<verdict>[^|]+) \| [^|]+ \| "
    r"(?P<holds>[^|]+) \| (?P<diag>.*) \|$"
)
#: Residuals and timings: the digits that may differ between machines.
MACHINE_DIGITS = re.compile(r"[0-9]\.[0-9]e[+-][0-9]{2}|[0-9]+\.[0-9]+ s\b")


def summary_rows(markdown: str) -> dict[str, tuple[str, str, str, str]]:
    """id -> (equation number, verdict, holds under, diagnosis) from the summary table (residuals left out)."""
    rows = {}
    for line in markdown.splitlines():
        match = ROW.match(line)
        if match:
            rows[match["id"]] = (
                match["number"].strip(),
                match["verdict"].strip(),
                match["holds"].strip(),
                match["diag"].strip(),
            )
    return rows


def test_committed_errata_is_up_to_date():
    """Fails when docs/errata.md is stale: regenerate with `wip-pin check --markdown docs/errata.md`.

    Verdicts, readings and diagnoses must match; the residual digits may differ by rounding between machines.
    """
    committed_text = (ROOT / "docs" / "errata.md").read_text()
    current_text = report_to_markdown(run_check(wip_pin.WipParameters.default(), states=2000, seed=0))
    committed, current = summary_rows(committed_text), summary_rows(current_text)
    assert len(current) == len(committed) > 60
    assert committed == current
    # the whole document (findings, conventions, every entry), residual digits aside
    assert MACHINE_DIGITS.sub("#", committed_text) == MACHINE_DIGITS.sub("#", current_text)


def test_readme_starts_with_the_two_commands():
    lines = (ROOT / "README.md").read_text().splitlines()
    block = lines[lines.index("```bash") + 1 : lines.index("```")]
    assert block[0].endswith("wip-pin check")
    assert "pytest" in block[1]
    assert block[1].split("&& ")[-1] in (ROOT / ".ci" / "run").read_text()
