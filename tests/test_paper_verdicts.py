"""Every paper entry's verdict under every reading, pinned.

The expected sets come from working each equation by hand (the reasons are
written next to them), not from the tool's output: a test fails if any
verdict changes, in either direction.
"""

import pytest
from helpers.robots import segway_parameters
from helpers.verdicts import EXPECTED

import wip_pin
from wip_pin.paper import REGISTRY, run_check

#: States for the verdict tests: enough that every wrong equation shows at
#: some state (their residuals are >= 1e-3 almost everywhere).
STATES = 300


@pytest.fixture(scope="module", params=["default", "segway"])
def report(request):
    params = wip_pin.WipParameters.default() if request.param == "default" else segway_parameters()
    return run_check(params, states=STATES, seed=11)


def test_every_entry_is_pinned():
    assert sorted(EXPECTED) == sorted(e.id for e in REGISTRY.entries)
    assert len(REGISTRY.entries) >= 60


@pytest.mark.parametrize("entry_id", sorted(EXPECTED))
def test_verdicts_under_every_reading(report, entry_id):
    result = report.result(entry_id)
    assert set(result.holds_under) == EXPECTED[entry_id], {r.name for r in result.holds_under}


def test_primary_verdict_agrees_with_the_readings(report):
    for result in report.results:
        primary = result.primary
        assert result.verdict == ("holds" if primary in EXPECTED[result.entry.id] else "fails"), result.entry.id
        assert (result.verdict == "holds") == (not result.entry.has_correction), result.entry.id
