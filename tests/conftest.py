"""Fixtures shared by the test modules, and the hypothesis profiles.

Helpers that are not fixtures live in the ``helpers`` package next to this
file (pytest puts this directory on the import path); no test module
imports another.
"""

import os

import numpy as np
import pytest
from helpers.robots import ROBOTS
from hypothesis import HealthCheck, settings

import wip_pin

#: Examples per property (tests/test_properties.py): the properties take
#: about 10 s at this count here; each passed 3000 examples when its
#: tolerance was set ("thorough").
PROPERTY_EXAMPLES = 400
_PROPERTY_SETTINGS = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow]}
# "ci" (the default): the same examples in every run, so a failure reproduces;
# "dev": fresh random examples each run; "thorough": the tolerance-setting count.
settings.register_profile("ci", max_examples=PROPERTY_EXAMPLES, derandomize=True, print_blob=True, **_PROPERTY_SETTINGS)
settings.register_profile("dev", max_examples=PROPERTY_EXAMPLES, **_PROPERTY_SETTINGS)
settings.register_profile("thorough", max_examples=3000, **_PROPERTY_SETTINGS)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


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
