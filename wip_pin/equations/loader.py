r"""Execute a user's equation file statement by statement, as pytest runs a test module.

The file is Python and is executed with the user's rights: only check files
you trust. Each top-level statement is compiled and run on its own in one
namespace, so that an error in one (an exception, a malformed declaration,
an unknown symbol) is reported with its file and line while the others
still run. A syntax error blanks out the top-level statement that contains
it and the rest of the file is parsed again. ``from wip_pin.equations import
a, b, c`` is run one name at a time, so that one unknown name does not
unbind the others. Tracebacks are trimmed to the user's own frames.
"""

from __future__ import annotations

import ast
import builtins
import difflib
import sys
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from wip_pin.equations.declarations import (
    DeclarationError,
    FileCollector,
    Statement,
    StatementError,
    collecting,
    stop_collecting,
)
from wip_pin.equations.expr import ExpressionError
from wip_pin.equations.symbols import SYMBOLS
from wip_pin.exceptions import WipError

#: Most syntax errors recovered from in one file (each blanks one statement).
MAX_SYNTAX_ERRORS = 100

#: Largest equation file read [bytes]: a hand-written model is a few kB.
MAX_FILE_BYTES = 1_000_000

_CONTINUATIONS = ("else", "elif", "except", "finally", ")", "]", "}", "#", "@")


class EquationFileError(WipError):
    """The equation file cannot be used at all (missing, unreadable, not text, nothing declared)."""

    def __init__(self, path: str, reason: str):
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: {reason}")


@dataclass
class LoadedFile:
    """The statements an equation file declared, and the errors of the statements that could not run."""

    path: str
    statements: list[Statement] = field(default_factory=list)
    errors: list[StatementError] = field(default_factory=list)
    conventions: dict[str, str] = field(default_factory=dict)
    conventions_line: int | None = None
    source: str = ""

    def line_text(self, line: int) -> str:
        """The text of a line of the file (stripped), or ""."""
        lines = self.source.splitlines()
        return lines[line - 1].strip() if 0 < line <= len(lines) else ""


def read_source(path: str) -> str:
    """The file's text, or :class:`EquationFileError` saying why it cannot be read."""
    p = Path(path)
    if not p.exists():
        raise EquationFileError(path, "no such file (expected a Python equation file, see docs/equations.md)")
    if not p.is_file():
        raise EquationFileError(path, "is not a regular file (expected a Python equation file)")
    try:
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise EquationFileError(path, f"is {size} bytes: an equation file is at most {MAX_FILE_BYTES} bytes")
        data = p.read_bytes()
    except OSError as exc:
        raise EquationFileError(path, f"cannot be read ({exc.strerror})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise EquationFileError(path, f"is not UTF-8 text (byte {exc.start}): expected a Python file") from None


def _is_boundary(line: str) -> bool:
    """Whether a line starts a top-level statement (by its indentation: a heuristic for broken files)."""
    return bool(line) and not line[0].isspace() and not line.startswith(_CONTINUATIONS)


def _blank_statement(lines: list[str], line: int) -> None:
    """Blank the top-level statement around ``line`` (1-based), keeping the line count."""
    index = min(max(line - 1, 0), len(lines) - 1)
    start = index
    while start > 0 and not _is_boundary(lines[start]):
        start -= 1
    end = index + 1
    while end < len(lines) and not _is_boundary(lines[end]):
        end += 1
    for k in range(start, end):
        lines[k] = "\n"


def _syntax_message(exc: SyntaxError) -> tuple[str, str]:
    text = (exc.text or "").rstrip("\n")
    caret = ""
    if text and exc.offset:
        caret = "    " + text + "\n    " + " " * (max(exc.offset, 1) - 1) + "^"
    return f"SyntaxError: {exc.msg}", caret


def parse_recovering(source: str, path: str) -> tuple[ast.Module, list[StatementError]]:
    """The file's syntax tree without the statements that do not parse, and their errors."""
    lines = source.splitlines(keepends=True) or ["\n"]
    errors: list[StatementError] = []
    for _ in range(MAX_SYNTAX_ERRORS):
        try:
            return ast.parse("".join(lines), filename=path), errors
        except SyntaxError as exc:
            line = exc.lineno or 1
            message, caret = _syntax_message(exc)
            errors.append(StatementError(line, "syntax", message, caret))
            before = "".join(lines)
            _blank_statement(lines, line)
            if "".join(lines) == before:  # nothing left to blank: give up on the rest
                break
    raise EquationFileError(path, f"more than {MAX_SYNTAX_ERRORS} syntax errors: is it a Python file?")


def _split_imports(statement: ast.stmt) -> list[ast.stmt]:
    """``from wip_pin.equations import a, b`` as one statement per name (others unchanged)."""
    if isinstance(statement, ast.ImportFrom) and statement.module == "wip_pin.equations" and len(statement.names) > 1:
        out: list[ast.stmt] = []
        for alias in statement.names:
            node = ast.ImportFrom(module=statement.module, names=[alias], level=statement.level)
            ast.copy_location(node, alias)  # an unknown name is reported at its own line
            out.append(node)
        return out
    return [statement]


def _assigned_names(statement: ast.stmt) -> list[str]:
    names = []
    for node in ast.walk(statement):
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.append(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.append(node.name)
        elif isinstance(node, ast.alias):
            names.append((node.asname or node.name).split(".")[0])
    return names


def _user_frames(exc: BaseException, path: str) -> list[traceback.FrameSummary]:
    return [frame for frame in traceback.extract_tb(exc.__traceback__) if frame.filename == path]


def _describe(exc: Exception, statement: ast.stmt, path: str, failed: dict[str, int]) -> StatementError:
    from wip_pin.equations import UnknownSymbolError

    frames = _user_frames(exc, path)
    line = frames[-1].lineno if frames and frames[-1].lineno else statement.lineno
    trace = "".join(traceback.format_list(frames)).rstrip("\n") if len(frames) > 1 else ""
    if isinstance(exc, UnknownSymbolError):
        return StatementError(line, "unknown symbol", str(exc))
    if isinstance(exc, (DeclarationError, ExpressionError)):
        return StatementError(line, "declaration", str(exc), trace)
    if isinstance(exc, NameError):
        name = getattr(exc, "name", None) or ""
        message = f"NameError: {exc}"
        if name in failed:
            message += f" (its definition at line {failed[name]} failed)"
            return StatementError(line, "exception", message, trace)
        if name in SYMBOLS:
            return StatementError(line, "unknown symbol", f"{message}: import it, from wip_pin.equations import {name}")
        close = difflib.get_close_matches(name, list(SYMBOLS), n=2, cutoff=0.6)
        if close:
            return StatementError(line, "unknown symbol", f"{message}: did you mean {' or '.join(close)}?")
        return StatementError(line, "exception", message, trace)
    if isinstance(exc, (ImportError, ModuleNotFoundError)):
        return StatementError(line, "exception", f"{type(exc).__name__}: {exc}", trace)
    text = "".join(traceback.format_list(frames)).rstrip("\n")
    return StatementError(line, "exception", f"{type(exc).__name__}: {exc}", text)


def load_equation_file(path: str) -> LoadedFile:
    """Execute an equation file and collect what it declares (see the module docstring).

    Raises:
        EquationFileError: When the file cannot be used at all.
    """
    filename = str(path)  # tracebacks name the file as the user named it
    source = read_source(path)
    tree, errors = parse_recovering(source, filename)
    collector = FileCollector(filename)
    collector.errors.extend(errors)
    namespace: dict = {"__name__": "__wip_pin_equations__", "__file__": filename, "__builtins__": builtins}
    failed: dict[str, int] = {}
    token = collecting(collector)
    directory = str(Path(filename).resolve().parent)
    sys.path.insert(0, directory)  # the file may import helpers beside it, as under pytest
    try:
        for top in tree.body:
            for statement in _split_imports(top):
                collector.current_line = statement.lineno
                code = compile(ast.Module(body=[statement], type_ignores=[]), filename, "exec")
                try:
                    exec(code, namespace)
                except SystemExit:
                    collector.errors.append(StatementError(statement.lineno, "exception", "the file called exit()"))
                except Exception as exc:  # the user's error: reported for this statement, the others run
                    collector.errors.append(_describe(exc, statement, filename, failed))
                    for name in _assigned_names(statement):
                        failed.setdefault(name, statement.lineno)
    finally:
        stop_collecting(token)
        if sys.path and sys.path[0] == directory:
            sys.path.pop(0)
    if not collector.statements and not collector.errors:
        raise EquationFileError(
            path, "declares no statement (call identity(), accelerations(), mass_matrix()... see docs/equations.md)"
        )
    collector.errors.sort(key=lambda e: e.line)
    lines = source.splitlines()
    for error in collector.errors:
        if 0 < error.line <= len(lines):
            error.source = lines[error.line - 1].strip()
    return LoadedFile(
        path, collector.statements, collector.errors, collector.conventions, collector.conventions_line, source
    )
