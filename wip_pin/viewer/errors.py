"""Exceptions of the Meshcat replay, subclasses of :class:`wip_pin.WipError`.

The command line prints them as one line and exits with code 2, like every
other error a user can cause.
"""

from __future__ import annotations

from wip_pin.exceptions import WipError


class ViewerError(WipError):
    """The Meshcat server cannot be started, reached or driven.

    Args:
        reason: What went wrong, and what the user can do about it.
    """

    def __init__(self, reason: str):
        self.reason = reason
        super().__init__(f"meshcat viewer: {reason}")


class HostError(ViewerError):
    """An address the live viewer refuses to listen on (or cannot resolve).

    Args:
        host: The address that was given.
        reason: Why it is refused, and what would be accepted.
    """

    def __init__(self, host: str, reason: str):
        self.host = host
        ViewerError.__init__(self, f"host '{host}': {reason}")


__all__ = ["HostError", "ViewerError"]
