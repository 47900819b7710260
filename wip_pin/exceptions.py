"""Exceptions of wip_pin, rooted at :class:`WipError`.

Every error a user can cause (a bad parameter, an unreadable file, a state the
geometry does not allow) is a subclass of :class:`WipError`. Each exception
builds its own one-line message naming the field or file at fault and what
would have been valid, so that the command line can print it as is and exit
with code 2. Anything else escaping the library is a bug of ours.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def _rebuild_error(cls: type[WipError], args: tuple, state: dict) -> WipError:
    """The error ``cls`` with these ``args`` and attributes, without running its ``__init__`` again."""
    error = cls.__new__(cls)
    error.args = args
    error.__dict__.update(state)
    return error


class WipError(Exception):
    """Base class of every error the wip_pin library raises on purpose."""

    def __reduce__(self):
        # the subclasses build their message from several arguments, which the default pickling of an
        # exception (calling the class with self.args, the message alone) cannot pass back: worker
        # processes send errors to the parent this way (wip_pin.workers)
        return (_rebuild_error, (type(self), self.args, self.__dict__))


class ParameterError(WipError, ValueError):
    """A physical parameter is missing, of the wrong type or out of range.

    Args:
        field: Name of the offending field (a ``WipParameters`` attribute or a
            TOML key).
        value: The value that was given.
        expected: What would have been valid, in words.
        source: Optional file the value came from.
    """

    def __init__(self, field: str, value: object, expected: str, source: str | None = None):
        self.field = field
        self.value = value
        self.expected = expected
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(f"{where}parameter '{field}' = {value!r} is invalid: expected {expected}")


class ParameterFileError(WipError):
    """A parameter file cannot be read or is not valid TOML."""

    def __init__(self, path: str, reason: str):
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: {reason}")


class UrdfError(WipError):
    """A URDF cannot be read, or does not describe a WIP this tool can model.

    Args:
        source: File path or a short description of the URDF text.
        reason: What is wrong, and what would be valid.
    """

    def __init__(self, source: str, reason: str):
        self.source = source
        self.reason = reason
        super().__init__(f"{source}: {reason}")


class NotExpressibleError(UrdfError):
    """A valid two-wheeled URDF that ``WipParameters`` cannot express.

    The Pinocchio model, the reduced dynamics, simulation and replay work for
    such a robot; only the paper's closed forms (which assume the symmetric
    robot of ``WipParameters``) do not apply.
    """


class StateError(WipError, ValueError):
    """A state, an input or a numerical option is invalid (NaN, out of range...).

    Args:
        field: Name of the offending quantity (``alpha``, ``dt``...).
        value: The value that was given.
        expected: What would have been valid.
    """

    def __init__(self, field: str, value: object, expected: str):
        self.field = field
        self.value = value
        self.expected = expected
        super().__init__(f"'{field}' = {value!r} is invalid: expected {expected}")


class ChoiceError(WipError, ValueError):
    """A name (scenario, basis, reading...) is not one of the known ones."""

    def __init__(self, what: str, name: str, valid: Iterable[str], listing: str | None = None):
        self.what = what
        self.name = name
        self.valid = sorted(valid)
        if listing is None:
            super().__init__(f"unknown {what} '{name}': valid are {', '.join(self.valid)}")
            return
        # a long list: the closest names only, and where to see them all
        close = difflib.get_close_matches(name, self.valid, n=5, cutoff=0.5)
        if not close:
            close = [v for v in self.valid if name.lower() in v.lower() or v.lower() in name.lower()][:5]
        hint = f"did you mean {', '.join(close)}? " if close else ""
        super().__init__(f"unknown {what} '{name}': {hint}({listing} lists all {len(self.valid)})")


class TrajectoryFileError(WipError):
    """A trajectory file cannot be read or belongs to another robot."""

    def __init__(self, path: str, reason: str):
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: {reason}")


class OutputError(WipError):
    """An output file cannot be written (missing directory, permissions...)."""

    def __init__(self, path: str, reason: str):
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: cannot write: {reason}")


class ConstraintError(WipError):
    """The rolling constraints are inconsistent for this model or state."""


class SimulationError(WipError):
    """A run that cannot go on: a non-finite state, or the adaptive integrator failing."""
