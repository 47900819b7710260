"""Committed generated documents match what the code generates now."""

import re
from pathlib import Path

import wip_pin
from wip_pin.paper import run_check
from wip_pin.paper.report import report_to_markdown

ROOT = Path(__file__).resolve().parents[1]
ROW = re.compile(
    r"^\| \[`(?P<id>[^`]+)`\]\(#[^)]*\) \| (?P<verdict>[^|]+) \| [^|]+ \| (?P<holds>[^|]+) \| (?P<diag>.*) \|$"
)


def summary_rows(markdown: str) -> dict[str, tuple[str, str, str]]:
    """id -> (verdict, holds under, diagnosis) from the summary table (residual numbers left out)."""
    rows = {}
    for line in markdown.splitlines():
        match = ROW.match(line)
        if match:
            rows[match["id"]] = (match["verdict"].strip(), match["holds"].strip(), match["diag"].strip())
    return rows


def test_committed_errata_is_up_to_date():
    """Fails when docs/errata.md is stale: regenerate with `wip-pin check --markdown docs/errata.md`.

    Verdicts, readings and diagnoses must match; the residual digits may differ by rounding between machines.
    """
    committed = summary_rows((ROOT / "docs" / "errata.md").read_text())
    current = summary_rows(report_to_markdown(run_check(wip_pin.WipParameters.default(), states=2000, seed=0)))
    assert len(current) == len(committed) > 60
    assert committed == current


def test_readme_starts_with_the_two_commands():
    lines = (ROOT / "README.md").read_text().splitlines()
    block = lines[lines.index("```bash") + 1 : lines.index("```")]
    assert block[0].endswith("wip-pin check")
    assert "pytest" in block[1]
    assert block[1].split("&& ")[-1] in (ROOT / ".ci" / "run").read_text()
