"""dynamicisttoolkit's bicycle module (``dtk.bicycle``), the bicycle tests' independent reference.

Imported when a test first asks for it, not when a module is collected: the
import takes about a second (it brings matplotlib and more), and every xdist
worker collects every module, while the tests that use it run on one or two.
"""

from __future__ import annotations

import pytest


def dtk_bicycle():
    """The ``dtk.bicycle`` module; the test is skipped when dynamicisttoolkit (a test dependency) is missing."""
    return pytest.importorskip("dtk.bicycle", reason="dynamicisttoolkit is a test dependency")
