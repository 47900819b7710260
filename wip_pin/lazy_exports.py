"""Public names of a package loaded on first use (PEP 562).

``import wip_pin`` and ``import wip_pin.viewer`` must stay cheap (no
Pinocchio, meshcat or matplotlib at import): a package lists where each of
its public names lives, and this module gives it the module-level
``__getattr__`` and ``__dir__`` that import the name's module on first use.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_exports(
    package: str, exports: Mapping[str, str], namespace: dict[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of ``package``.

    Args:
        package: The package's dotted name (for the AttributeError's message).
        exports: Each public name -> the dotted module that defines it.
        namespace: The package's ``globals()``; a loaded name is stored there,
            so that the next access does not come back here.
    """

    def __getattr__(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted([*namespace, *exports])

    return __getattr__, __dir__
