"""What a bad-input error of the command line looks like: one line on stderr, no traceback."""

from __future__ import annotations


def assert_one_line_error(captured_err: str, command: str, *needles: str) -> None:
    """``captured_err`` is one line ``wip-pin COMMAND: error: ...`` holding every needle, with no traceback."""
    lines = captured_err.strip().splitlines()
    assert len(lines) == 1, captured_err
    assert lines[0].startswith(f"wip-pin {command}: error:")
    for needle in needles:
        assert needle in lines[0]
    assert "Traceback" not in captured_err
