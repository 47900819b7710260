"""The check's outputs: JSON schema, Markdown errata, CLI behaviour."""

import json
import math

import pytest

import wip_pin
from wip_pin.cli import main
from wip_pin.paper import REGISTRY, run_check
from wip_pin.paper.check import NEEDS_PAPER_SYMBOLS
from wip_pin.paper.errata import report_to_markdown
from wip_pin.paper.readings import ALL_READINGS, Reading
from wip_pin.paper.report import describe_readings, report_to_json
from wip_pin.paper.table import report_to_table

READING_KEYS = {
    "track": {"full", "half"},
    "wheel_angles": {"absolute", "relative"},
    "torque": {"zero", "random", "random-no-reaction"},
}


@pytest.fixture(scope="module")
def report():
    return run_check(wip_pin.WipParameters.default(), states=60, seed=3)


def test_json_follows_the_schema(report):
    document = json.loads(report_to_json(report))
    assert isinstance(document["paper"], str) and "Symmetries" in document["paper"]
    assert document["robot"] == wip_pin.WipParameters.default().to_dict()
    assert document["states"] == 60 and document["seed"] == 3
    assert len(document["entries"]) == len(REGISTRY.entries)
    for entry in document["entries"]:
        assert set(entry) >= {
            "id",
            "section",
            "verdict",
            "max_rel_residual",
            "holds_under",
            "readings",
            "diagnosis",
            "dimensionally_consistent",
            "corrected",
            "corrected_max_rel_residual",
        }
        assert entry["verdict"] in ("holds", "fails")
        assert math.isfinite(entry["max_rel_residual"])
        assert (entry["verdict"] == "holds") == (entry["max_rel_residual"] < document["holds_tolerance"])
        assert len(entry["readings"]) == 12
        for reading in entry["readings"]:
            for key, values in READING_KEYS.items():
                assert reading[key] in values
            assert reading["verdict"] in ("holds", "fails")
        assert entry["holds_under"] == [
            f"{r['track']}/{r['wheel_angles']}/{r['torque']}" for r in entry["readings"] if r["verdict"] == "holds"
        ]
        assert isinstance(entry["dimensionally_consistent"], bool)
        if entry["verdict"] == "fails":
            assert isinstance(entry["corrected"], str) and entry["corrected_max_rel_residual"] < 1e-9
        else:
            assert entry["corrected"] is None and entry["corrected_max_rel_residual"] is None
        assert entry["diagnosis"]


def test_markdown_errata_stands_on_its_own(report):
    text = report_to_markdown(report)
    assert text.startswith("# Errata")
    for heading in ("How to read this report", "Readings", "Residual", "Units", "Summary table"):
        assert heading in text
    for result in report.results:
        entry = result.entry
        assert f"`{entry.id}`" in text
        assert entry.printed_latex in text
        if entry.corrected_latex:
            assert entry.corrected_latex in text
    assert text.count("Verdict: fails") == sum(r.verdict == "fails" for r in report.results)
    assert "nan" not in text.lower().replace("nonholonomic", "")


def test_table_lists_every_entry(report):
    table = report_to_table(report)
    for result in report.results:
        assert result.entry.id in table
    assert "corrected forms:" in " ".join(table.splitlines()[-2:])


def test_reading_descriptions():
    assert describe_readings([]) == "none"
    assert describe_readings(list(ALL_READINGS)) == "all"
    absolute = [r for r in ALL_READINGS if r.wheel_angles == "absolute"]
    assert describe_readings(absolute) == "absolute wheel angles"
    assert describe_readings([Reading("half", "absolute", t) for t in ("zero", "random", "random-no-reaction")]) == (
        "d = half-track, absolute wheel angles"
    )


def test_cli_check_writes_json_and_markdown(tmp_path, capsys):
    json_path, md_path = tmp_path / "r.json", tmp_path / "errata.md"
    code = main(["check", "--states", "40", "--seed", "5", "--json", str(json_path), "--markdown", str(md_path)])
    out = capsys.readouterr().out
    assert code == 0
    assert "constraint_eqn1" in out and "fails" in out
    assert json.loads(json_path.read_text())["seed"] == 5
    assert md_path.read_text().startswith("# Errata")


def test_cli_check_exit_1_when_a_correction_fails(monkeypatch, capsys):
    from wip_pin.paper import check as check_module

    broken = check_module.EntryResult.corrected_holds
    monkeypatch.setattr(
        check_module.EntryResult,
        "corrected_holds",
        property(lambda self: False if self.entry.id == "constraint_eqn1" else broken.fget(self)),
    )
    code = main(["check", "--states", "10", "--only", "constraint_eqn1"])
    assert code == 1
    assert "constraint_eqn1" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["check", "--states", "0"], "'states' = 0"),
        (["check", "--seed", "-1"], "'seed' = -1"),
        (["check", "--only", "no_such_equation"], "unknown paper entry"),
        (["check", "--params", "/nonexistent.toml"], "no such parameter file"),
    ],
)
def test_cli_check_bad_input(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_non_expressible_robot_is_reported_not_failed(capsys, tmp_path):
    text = wip_pin.build_urdf(wip_pin.WipParameters.default())
    text = text.replace('ixy="0" ixz="0" iyy="0.0125"', 'ixy="0" ixz="0.001" iyy="0.0125"')
    path = tmp_path / "tilted.urdf"
    path.write_text(text)
    report = run_check(wip_pin.load_wip(path), states=10, seed=0)
    assert "products of inertia" in report.not_evaluable_reason
    for r in report.results:
        if r.not_evaluable:
            assert r.entry.explicit and r.not_evaluable == NEEDS_PAPER_SYMBOLS
        else:
            assert r.verdict in ("holds", "fails") and r.corrected_holds in (True, None)
    assert report.result("constraint_eqn1").verdict == "fails" and report.result("lagrangian").not_evaluable
    assert main(["check", "--urdf", str(path), "--states", "10", "--quiet"]) == 0
    assert "not evaluable" in capsys.readouterr().out


def test_unbalanced_wheel_makes_even_the_general_forms_not_evaluable(tmp_path):
    """A wheel whose COM is off its axle: M depends on the wheel angle, which the truth side does not allow."""
    text = wip_pin.build_urdf(wip_pin.WipParameters.default())
    marker = '<link name="left_wheel">\n    <inertial>\n      <origin xyz="0 0 0" rpy="0 0 0"/>'
    assert marker in text
    text = text.replace(marker, marker.replace('xyz="0 0 0"', 'xyz="0.01 0 0"'))
    report = run_check(wip_pin.load_wip(text), states=5, seed=0)
    assert all(r.verdict == "not evaluable" for r in report.results)
    general = [r for r in report.results if not r.entry.explicit]
    assert general and all("pitch only" in r.not_evaluable for r in general)


def test_entries_come_in_the_papers_order(report):
    from wip_pin.paper.printed.entry import SECTIONS

    ids = [r.entry.id for r in report.results]
    assert ids[0] == "wheel_constraint.contact_points" and ids[-1] == "appendix.action"
    sections = [r.entry.section for r in report.results]
    assert sections == sorted(sections, key=SECTIONS.index)
    assert ids.index("constraint_eqn1") < ids.index("lagrangian") < ids.index("X1.case1") < ids.index("eqn:8")
