import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from robots import ROBOTS  # noqa: E402

import wip_pin  # noqa: E402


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
