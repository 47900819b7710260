"""Fixtures shared by the test modules, the hypothesis profiles, and how tests share xdist workers.

Helpers that are not fixtures live in the ``helpers`` package next to this
file (pytest puts this directory on the import path); no test module
imports another.

The suite runs on every core (pytest-xdist, ``-n auto --dist loadgroup`` in
pyproject.toml, a worker per core and one more; ``-n 0`` runs it in one process). Tests that share an
expensive setup run on one worker so that it is built once
(:func:`pytest_collection_modifyitems`); everything else is spread test by test.
"""

import os

import numpy as np
import pytest
from helpers.robots import ROBOTS
from hypothesis import HealthCheck, settings

import wip_pin

#: Examples per property (tests/test_properties.py); each passed 3000
#: examples when its tolerance was set ("thorough").
PROPERTY_EXAMPLES = 400
_PROPERTY_SETTINGS = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow]}
# "ci" (the default): the same examples in every run and on every worker, so a failure reproduces, and no
# example database (derandomize implies none: nothing is written into the work tree, nothing is shared between
# parallel workers); "dev": fresh random examples each run; "thorough": the tolerance-setting count.
settings.register_profile(
    "ci", max_examples=PROPERTY_EXAMPLES, derandomize=True, database=None, print_blob=True, **_PROPERTY_SETTINGS
)
settings.register_profile("dev", max_examples=PROPERTY_EXAMPLES, **_PROPERTY_SETTINGS)
settings.register_profile("thorough", max_examples=3000, **_PROPERTY_SETTINGS)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def _draw_no_constants_from_the_package() -> None:
    """Make "ci" draw the same examples whatever ran before it on the worker.

    Hypothesis mixes into its draws constants read from the source of the
    project's modules imported so far (wip_pin imports lazily), so the
    examples of a derandomized test depended on which tests ran earlier in the
    same process: on the schedule of the xdist workers, or on ``-k``
    (measured: 400 parameter draws differed after importing wip_pin.viewer).
    No public setting turns this off; without this private hook (a later
    hypothesis) the profile fails loudly rather than silently varying.
    """
    from hypothesis.internal.conjecture import providers
    from hypothesis.internal.constants_ast import Constants

    if not hasattr(providers, "_get_local_constants"):
        raise RuntimeError("hypothesis no longer has providers._get_local_constants: update tests/conftest.py")
    no_constants = Constants()
    providers._get_local_constants = lambda: no_constants


if settings.get_current_profile_name() == "ci":
    _draw_no_constants_from_the_package()


def pytest_xdist_auto_num_workers(config: pytest.Config) -> int | None:
    """``-n auto``: a worker per core and one more, unless PYTEST_XDIST_AUTO_NUM_WORKERS says otherwise.

    Part of the suite waits rather than computes (real ``wip-pin`` processes,
    meshcat servers, chromium rendering a page): the spare worker computes
    meanwhile.
    """
    if os.environ.get("PYTEST_XDIST_AUTO_NUM_WORKERS"):
        return None  # xdist's own hook reads it
    return len(os.sched_getaffinity(0)) + 1


#: xdist group of the browser tests: one worker runs them all (no two chromiums rendering at once on two cores).
BROWSER_GROUP = "browser"


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Put the tests that share an expensive setup on one xdist worker (``--dist loadgroup``).

    A module with a browser test joins the browser group; the tests of a
    module that use one of its module-scoped fixtures (a simulation, a check
    run, a file) form one group named after the module, so that the fixture is
    built once and not once on each worker. Other tests are spread one by one.
    Marks set by hand win.
    """
    browser_modules = {item.module.__name__ for item in items if item.get_closest_marker("browser")}
    for item in items:
        if item.get_closest_marker("xdist_group") is not None:
            continue
        module = item.module.__name__
        if module in browser_modules:
            item.add_marker(pytest.mark.xdist_group(BROWSER_GROUP))
        elif any(
            definition.scope == "module"
            for definitions in item._fixtureinfo.name2fixturedefs.values()
            for definition in definitions
        ):
            item.add_marker(pytest.mark.xdist_group(module))


@pytest.fixture(scope="module")
def browser():
    """Debian's headless chromium (playwright ``Browser``), one per module; tests open their own pages.

    Not one per session: between its calls playwright's sync API leaves its
    asyncio loop marked as running, which later tests on the worker must not see.
    """
    from helpers.browser import launch_chromium

    with launch_chromium() as chromium:
        yield chromium


@pytest.fixture(params=sorted(ROBOTS))
def wip(request) -> wip_pin.WipModel:
    """Each test robot, loaded into Pinocchio."""
    return wip_pin.load_wip(ROBOTS[request.param]())


@pytest.fixture
def default_wip() -> wip_pin.WipModel:
    return wip_pin.load_wip(wip_pin.WipParameters.default())


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


@pytest.fixture
def replay_command():
    """Start ``wip-pin replay`` with ``replay_command(*argv)``; every command and its server end at teardown."""
    from helpers.viewer_processes import ReplayCommand

    started: list = []

    def start(*argv: str):
        started.append(ReplayCommand(*argv))
        return started[-1]

    yield start
    for command in started:
        command.close()
