"""Run independent pieces of work in forked worker processes, results as they arrive.

The check spends its time in Pinocchio calls and numpy, which hold the GIL
or are too short to release it usefully, so threads do not help; its chunks
of states are independent, so processes do. Workers are **forked**: they
inherit the loaded robot, the entries and every import, where a spawned
interpreter would spend longer importing Pinocchio than a chunk takes.

:func:`map_in_workers` gives worker ``k`` of ``jobs`` the items ``k, k +
jobs, ...`` (equal-sized items keep the workers equally busy) and yields
``(index, result)`` as results come back through one pipe per worker. The
guarantees a command line needs:

* a worker never prints: an exception in it comes back through its pipe and
  is raised in the parent (as :class:`WorkerError` when it cannot be sent
  as it is);
* a worker that dies without reporting (killed, out of memory, a crash in
  native code) raises :class:`WorkerError` naming its exit status; nothing
  waits forever;
* however the parent leaves (results consumed, an exception, Ctrl-C, the
  command line's SIGTERM), every worker is terminated and reaped before
  :func:`map_in_workers` returns or raises. Workers ignore SIGINT (the
  terminal sends it to the whole process group; the parent alone decides)
  and die on SIGTERM.
"""

from __future__ import annotations

import gc
import multiprocessing
import os
import pickle
import signal
from collections.abc import Callable, Generator, Sequence
from multiprocessing.connection import Connection, wait
from typing import Any, TypeVar

from wip_pin.exceptions import StateError, WipError

Item = TypeVar("Item")
Result = TypeVar("Result")

#: Most worker processes a caller may ask for (far above any core count this
#: tool is run on; a larger request is a typo, not a machine).
MAX_JOBS = 256

#: Seconds a terminated worker is given to exit before it is killed.
TERMINATE_GRACE = 5.0


class WorkerError(WipError):
    """A worker process died, or failed with an exception that could not be sent back."""


def usable_cpus() -> int:
    """Number of CPUs this process may run on (its affinity mask where the system has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def check_jobs(jobs: object) -> int:
    """``jobs`` as an int in [1, :data:`MAX_JOBS`], or :class:`~wip_pin.exceptions.StateError`."""
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= MAX_JOBS:
        raise StateError("jobs", jobs, f"a whole number of worker processes from 1 to {MAX_JOBS}")
    return jobs


def _how_it_ended(exitcode: int | None) -> str:
    """A worker's end in words: its exit status, or the signal that killed it."""
    if exitcode is None:
        return "still running"
    if exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit status {exitcode}"


def _worker(function: Callable[[Any], Any], items: Sequence[tuple[int, Any]], connection: Connection) -> None:
    """Body of one worker: each result, then ``("done",)``; an exception is sent instead, never printed."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        for index, item in items:
            connection.send(("result", index, function(item)))
        connection.send(("done",))
    except BaseException as exc:  # noqa: BLE001 - every failure goes to the parent, none to stderr
        try:
            pickle.loads(pickle.dumps(exc))  # what the parent will read back, tried here where it can be mended
            connection.send(("error", exc))
        except Exception:  # noqa: BLE001 - an exception pickle cannot carry, there or back
            connection.send(("error", WorkerError(f"a worker failed: {type(exc).__name__}: {exc}")))
    finally:
        connection.close()


def map_in_workers(
    function: Callable[[Item], Result],
    items: Sequence[Item],
    jobs: int,
    while_waiting: Callable[[], None] | None = None,
) -> Generator[tuple[int, Result], None, None]:
    """Yield ``(index, function(items[index]))`` for every item, computed in ``jobs`` forked workers.

    The order is that of completion. ``function`` and the items are
    inherited through the fork, not pickled; results and exceptions are
    pickled back. With ``jobs`` of 1 or a single item the work runs in this
    process, in order. ``while_waiting`` is other work of the parent's, run
    once in this process while the workers compute (first, when there are
    none), so that the parent does not sit idle.

    Raises:
        WorkerError: A worker died without reporting, or its exception could
            not be sent back.
        Exception: Whatever ``function`` raised in a worker.
    """
    jobs = min(check_jobs(jobs), len(items))
    if jobs <= 1:
        if while_waiting is not None:
            while_waiting()
        for index, item in enumerate(items):
            yield index, function(item)
        return
    context = multiprocessing.get_context("fork")
    workers: list[tuple[Any, Connection]] = []
    try:
        gc.freeze()  # the inherited objects out of the workers' collections: no copy-on-write of their pages
        try:
            for k in range(jobs):
                receiver, sender = context.Pipe(duplex=False)
                share = [(index, items[index]) for index in range(k, len(items), jobs)]
                process = context.Process(target=_worker, args=(function, share, sender), daemon=True)
                process.start()
                sender.close()  # the worker holds the only writing end: its death closes the pipe
                workers.append((process, receiver))
        finally:
            gc.unfreeze()
        if while_waiting is not None:
            while_waiting()
        running = {receiver: process for process, receiver in workers}
        while running:
            for ready in wait(list(running)):
                assert isinstance(ready, Connection)
                try:
                    message = ready.recv()
                except EOFError:  # the pipe closed without "done": the worker died
                    process = running.pop(ready)
                    process.join(TERMINATE_GRACE)
                    raise WorkerError(
                        f"a worker process died without finishing ({_how_it_ended(process.exitcode)})"
                    ) from None
                if message[0] == "result":
                    yield message[1], message[2]
                elif message[0] == "done":
                    running.pop(ready).join(TERMINATE_GRACE)
                else:
                    raise message[1]
    finally:
        for process, receiver in workers:
            if process.is_alive():
                process.terminate()
            process.join(TERMINATE_GRACE)
            if process.is_alive():
                process.kill()
                process.join()
            receiver.close()


__all__ = ["MAX_JOBS", "WorkerError", "check_jobs", "map_in_workers", "usable_cpus"]
