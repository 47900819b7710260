"""Defaults of the replay that the command line shows in its help, without importing meshcat."""

#: Default frame rate of an exported animation [frames/s].
DEFAULT_EXPORT_FPS = 30.0
#: Default frame rate of the live viewer, in frames per second of wall time.
DEFAULT_LIVE_FPS = 30.0
#: The default, and the only address accepted without ``allow_remote``.
LOOPBACK_HOST = "127.0.0.1"

__all__ = ["DEFAULT_EXPORT_FPS", "DEFAULT_LIVE_FPS", "LOOPBACK_HOST"]
