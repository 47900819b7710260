"""The paper's check in worker processes: the same report to the bit, progress, errors, the CLI option."""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import pytest
from helpers.cli_errors import assert_one_line_error

import wip_pin
from wip_pin.paper import REGISTRY, run_check
from wip_pin.paper import check as check_module
from wip_pin.paper.residuals import NonFiniteTermError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "equations"


def _figures(report):
    return [
        (r.entry.id, [(x.reading, x.max_rel_residual) for x in r.readings], r.alternative_max_rel_residual, r.units)
        for r in report.results
    ]


def test_any_number_of_workers_gives_the_report_of_one_process_to_the_bit(monkeypatch, tmp_path):
    monkeypatch.setattr(check_module, "CHUNK_STATES", 9)  # 50 states: six chunks, in two and in three workers
    params = wip_pin.WipParameters.default()
    one = run_check(params, states=50, seed=4, jobs=1)
    chunk_worst = check_module._chunk_worst

    def recording(*args):  # runs in the workers: which process evaluated each chunk
        with open(tmp_path / "pids", "a") as pids:
            pids.write(f"{os.getpid()}\n")
        return chunk_worst(*args)

    monkeypatch.setattr(check_module, "_chunk_worst", recording)
    for jobs in (2, 3):
        (tmp_path / "pids").write_text("")
        calls: list[int] = []
        several = run_check(
            params, states=50, seed=4, jobs=jobs, progress=lambda done, _, calls=calls: calls.append(done)
        )
        pids = (tmp_path / "pids").read_text().split()
        assert len(pids) == 6 and len(set(pids)) == jobs and str(os.getpid()) not in pids
        assert _figures(several) == _figures(one)
        assert len(calls) == 6 and calls == sorted(calls) and calls[-1] == 50  # one call per chunk, to the end
        assert sorted(b - a for a, b in zip([0, *calls], calls, strict=False)) == [5, 9, 9, 9, 9, 9]


def test_an_entry_that_breaks_in_a_worker_is_the_check_error_of_one_process(monkeypatch):
    monkeypatch.setattr(check_module, "CHUNK_STATES", 5)

    def broken(ctx, corrected):
        raise NonFiniteTermError("non-finite term")

    entry = dataclasses.replace(REGISTRY.entries[0], terms=broken)
    for jobs in (1, 2):
        with pytest.raises(check_module.CheckError, match=f"^{entry.id}: a term is not finite$"):
            run_check(wip_pin.WipParameters.default(), states=20, entries=[entry], units=False, jobs=jobs)


@pytest.mark.parametrize("jobs", [0, 257, -2])
def test_a_bad_job_count_is_refused_before_any_work(jobs):
    with pytest.raises(wip_pin.StateError, match="'jobs'"):
        run_check(wip_pin.WipParameters.default(), states=10, jobs=jobs)


def test_the_command_line_takes_jobs_and_refuses_them_with_an_equation_file(capsys, tmp_path):
    from wip_pin.cli import main

    assert main(["check", "--states", "30", "--jobs", "2", "--quiet"]) == 0
    assert "hold" in capsys.readouterr().out
    code = main(["check", "--equations", str(EXAMPLES / "paper_case2.py"), "--jobs", "2"])
    assert code == 2
    assert_one_line_error(capsys.readouterr().err, "check", "'--jobs' = 2", "no --jobs with --equations")
