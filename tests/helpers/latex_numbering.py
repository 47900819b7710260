r"""Equation numbers of a LaTeX source, counted the way amsmath typesets them (a test helper).

A reference for the package's table of typeset equation numbers
(:mod:`wip_pin.paper.numbering`): every numbered display environment
(``equation``, ``align``, ``eqnarray``, ``gather``, ``multline``) is split into
its rows at top-level ``\\`` (a ``\\`` inside a nested ``split``, ``array`` or
``bmatrix`` does not end a row); a row carries the next number unless it holds
``\nonumber`` or ``\notag``. Starred environments, ``$$ ... $$`` and ``\[ ... \]``
carry none. Sections are counted from ``\section``, ``\subsection`` and
``\subsubsection``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

NUMBERED = ("equation", "align", "eqnarray", "gather", "multline")
DISPLAY = re.compile(
    r"\\begin\{(?P<env>equation\*?|align\*?|eqnarray\*?|gather\*?|multline\*?)\}|\$\$|\\\[",
)
SECTIONING = re.compile(r"\\(?P<level>section|subsection|subsubsection)\*?\{(?P<title>(?:[^{}]|\{[^{}]*\})*)\}")
LABEL = re.compile(r"\\label\{(?P<name>[^}]*)\}")


@dataclass(frozen=True)
class Row:
    """One typeset row of a display: its span in the source and its number (None: unnumbered)."""

    start: int
    end: int
    number: int | None
    display: int  # index of the display environment the row belongs to


def strip_comments(text: str) -> str:
    """The source with % comments blanked (same length, so positions are kept)."""
    return re.sub(r"(?<!\\)%[^\n]*", lambda m: " " * len(m.group()), text)


def _split_rows(body: str, offset: int) -> list[tuple[int, int]]:
    """Spans of the rows of an alignment body, split at top-level \\\\."""
    spans, depth, start, i = [], 0, 0, 0
    while i < len(body):
        if body.startswith("\\begin{", i):
            depth += 1
            i += 7
        elif body.startswith("\\end{", i):
            depth -= 1
            i += 5
        elif body.startswith("\\\\", i):
            if depth == 0:
                spans.append((offset + start, offset + i))
                start = i + 2
            i += 2
        else:
            i += 1
    spans.append((offset + start, offset + len(body)))
    return spans


def display_rows(text: str) -> list[Row]:
    """Every row of every display in the source, in order, with its typeset number."""
    text = strip_comments(text)
    rows: list[Row] = []
    number = 0
    position = 0
    display = -1
    while True:
        match = DISPLAY.search(text, position)
        if match is None:
            return rows
        env = match["env"]
        display += 1
        if env is None:  # $$ ... $$ or \[ ... \]
            closing = "$$" if match.group() == "$$" else "\\]"
            end = text.index(closing, match.end())
            rows.append(Row(match.start(), end + len(closing), None, display))
            position = end + len(closing)
            continue
        closing = f"\\end{{{env}}}"
        end = text.index(closing, match.end())
        body = text[match.end() : end]
        if env.endswith("*"):
            rows.append(Row(match.start(), end + len(closing), None, display))
        elif env in ("equation", "multline"):
            numbered = not re.search(r"\\(nonumber|notag)\b", body)
            number += numbered
            rows.append(Row(match.start(), end + len(closing), number if numbered else None, display))
        else:
            spans = _split_rows(body, match.end())
            for k, (start, stop) in enumerate(spans):
                row_text = text[start:stop]
                if k == len(spans) - 1 and not row_text.strip():
                    continue  # nothing after the last \\ (amsmath sets no empty row)
                numbered = not re.search(r"\\(nonumber|notag)\b", row_text)
                number += numbered
                begin = match.start() if k == 0 else start
                finish = end + len(closing) if k == len(spans) - 1 else stop
                rows.append(Row(begin, finish, number if numbered else None, display))
        position = end + len(closing)


def sections(text: str) -> list[tuple[int, str]]:
    """(position, "2 System description") for every sectioning command, numbered as typeset."""
    text = strip_comments(text)
    counters = [0, 0, 0]
    out = []
    for match in SECTIONING.finditer(text):
        level = ("section", "subsection", "subsubsection").index(match["level"])
        counters[level] += 1
        for deeper in range(level + 1, 3):
            counters[deeper] = 0
        number = ".".join(str(c) for c in counters[: level + 1])
        out.append((match.start(), f"{number} {match['title'].strip()}"))
    return out


def _row_number(rows: list[Row], index: int) -> int | None:
    """The number a row is typeset under: its own, else that of the next numbered row of its display.

    A multi-row equation (rows ended by ``\\nonumber \\\\``) carries one number on its last
    row, and a ``\\label`` on an earlier row refers to it (as pdflatex resolves it).
    """
    row = rows[index]
    if row.number is not None:
        return row.number
    for later in rows[index + 1 :]:
        if later.display != row.display:
            return None
        if later.number is not None:
            return later.number
    return None


def location(text: str, position: int) -> tuple[str, str]:
    """(equation number as typeset, section) of a position in the source.

    The number is "(12)" for a row of equation 12 and "unnumbered, after (12)" for
    an unnumbered display (or text) after equation 12.
    """
    rows = display_rows(text)
    last = None
    number = None
    for index, row in enumerate(rows):
        if row.start > position:
            break
        own = _row_number(rows, index)
        if row.start <= position < row.end:
            number = f"({own})" if own is not None else None
            break
        if row.number is not None:
            last = row.number
    if number is None:
        number = f"unnumbered, after ({last})" if last is not None else "unnumbered"
    section = next((name for start, name in reversed(sections(text)) if start <= position), "")
    return number, section


def label_numbers(text: str) -> dict[str, int]:
    """The number each \\label inside a display refers to (labels outside displays are left out)."""
    rows = display_rows(text)
    out = {}
    for match in LABEL.finditer(strip_comments(text)):
        for index, row in enumerate(rows):
            if row.start <= match.start() < row.end:
                number = _row_number(rows, index)
                if number is not None:
                    out[match["name"]] = number
                break
    return out
