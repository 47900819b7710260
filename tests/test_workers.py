"""Forked workers (wip_pin.workers): results, failures and clean-up, in real processes."""

from __future__ import annotations

import contextlib
import os
import signal
import time

import pytest

from wip_pin.exceptions import StateError
from wip_pin.workers import MAX_JOBS, WorkerError, check_jobs, map_in_workers, usable_cpus

#: Longest a test waits for a worker to be gone after the generator ended [s]:
#: termination and reaping take milliseconds; the margin is for a loaded machine.
REAPED_WITHIN = 10.0


def _square(x: int) -> tuple[int, int]:
    return x * x, os.getpid()


def _is_gone(pid: int) -> bool:
    """True when no process ``pid`` exists: a worker terminated and reaped (a zombie still has its entry)."""
    return not os.path.exists(f"/proc/{pid}")


def test_every_item_comes_back_once_computed_in_other_processes():
    results = dict(map_in_workers(_square, list(range(11)), 3))
    assert sorted(results) == list(range(11))
    assert all(value == index * index for index, (value, _) in results.items())
    pids = {pid for _, pid in results.values()}
    assert len(pids) == 3 and os.getpid() not in pids
    # worker k of 3 gets items k, k + 3, ...: one process per residue
    for k in range(3):
        assert len({results[i][1] for i in range(k, 11, 3)}) == 1


def test_one_job_or_one_item_runs_in_this_process_in_order():
    assert [(i, v) for i, (v, pid) in map_in_workers(_square, [4, 5], 1) if pid == os.getpid()] == [(0, 16), (1, 25)]
    assert [pid for _, (_, pid) in map_in_workers(_square, [7], 4)] == [os.getpid()]


def _fail_on_three(x: int) -> int:
    if x == 3:
        raise StateError("x", x, "anything but 3")
    return x


def test_an_exception_in_a_worker_is_raised_in_the_parent_as_it_was():
    with pytest.raises(StateError, match="'x' = 3 is invalid: expected anything but 3"):
        list(map_in_workers(_fail_on_three, list(range(6)), 2))


class _Unpicklable(Exception):
    def __init__(self, a, b):
        super().__init__(f"{a} and {b}")

    def __reduce__(self):
        raise TypeError("cannot pickle")


def _raise_unpicklable(x: int) -> int:
    raise _Unpicklable(x, "more")


def test_an_exception_that_cannot_be_sent_becomes_a_worker_error_with_its_text():
    with pytest.raises(WorkerError, match=r"_Unpicklable: 1 and more|_Unpicklable: 0 and more"):
        list(map_in_workers(_raise_unpicklable, [0, 1], 2))


def _die(x: int) -> int:
    if x == 1:
        os.kill(os.getpid(), signal.SIGKILL)
    if x == 2:
        os._exit(3)
    return x


@pytest.mark.parametrize(("items", "end"), [([0, 1], "killed by SIGKILL"), ([0, 2], "exit status 3")])
def test_a_worker_that_dies_is_an_error_naming_how_not_a_hang(items, end):
    with pytest.raises(WorkerError, match=f"died without finishing \\({end}\\)"):
        list(map_in_workers(_die, items, 2))


def _pid_then_sleep(x: int) -> int:
    if x >= 2:
        time.sleep(60)  # a long chunk: the parent leaves before it ends
    return os.getpid()


def _wait_until_gone(pids: set[int]) -> None:
    deadline = time.monotonic() + REAPED_WITHIN
    while not all(_is_gone(pid) for pid in pids):
        assert time.monotonic() < deadline, pids
        time.sleep(0.05)


def test_leaving_early_terminates_and_reaps_every_worker():
    start = time.monotonic()
    with contextlib.closing(map_in_workers(_pid_then_sleep, [0, 1, 2, 3], 2)) as results:
        pids = {next(results)[1], next(results)[1]}  # items 0 and 1, one per worker; 2 and 3 are long
    _wait_until_gone(pids)
    assert time.monotonic() - start < 30.0  # nobody waited for the 60 s sleeps


def test_an_exception_in_the_parent_terminates_every_worker():
    pids: set[int] = set()
    with pytest.raises(KeyboardInterrupt):
        for _, pid in map_in_workers(_pid_then_sleep, [0, 1, 2, 3], 2):
            pids.add(pid)
            if len(pids) == 2:
                raise KeyboardInterrupt
    _wait_until_gone(pids)


@pytest.mark.parametrize("jobs", [0, -1, MAX_JOBS + 1, 2.0, True, "2", None])
def test_a_job_count_outside_1_to_the_maximum_is_refused(jobs):
    with pytest.raises(StateError, match=f"'jobs' = .* from 1 to {MAX_JOBS}"):
        check_jobs(jobs)


def test_the_usable_cpus_are_this_process_affinity():
    assert usable_cpus() == len(os.sched_getaffinity(0)) >= 1


def test_every_error_of_wip_pin_survives_pickling_with_its_message_and_fields():
    import pickle

    from wip_pin.exceptions import ChoiceError, OutputError, ParameterError

    errors = [
        StateError("dt", -1.0, "a positive step"),
        ChoiceError("scenario", "recovr", ["recover", "drive"]),
        ParameterError("wheel_radius", 0.0, "> 0", source="robot.toml"),
        OutputError("out.json", "not a regular file"),
    ]
    for error in errors:
        copy = pickle.loads(pickle.dumps(error))
        assert type(copy) is type(error) and str(copy) == str(error) and vars(copy) == vars(error)


def test_the_parent_does_its_own_work_once_while_the_workers_compute():
    calls: list[tuple[int, int]] = []
    results = map_in_workers(_square, [1, 2, 3], 2, while_waiting=lambda: calls.append((os.getpid(), len(calls))))
    assert sorted(value for _, (value, _) in results) == [1, 4, 9]
    assert calls == [(os.getpid(), 0)]
    order: list[str] = []
    for _ in map_in_workers(lambda x: order.append("item"), [1, 2], 1, while_waiting=lambda: order.append("parent")):
        pass
    assert order == ["parent", "item", "item"]  # no workers: the parent's work first, then the items in order


def test_a_failure_of_the_parent_work_terminates_every_worker(tmp_path):
    def fail_once_both_workers_run() -> None:
        deadline = time.monotonic() + REAPED_WITHIN
        while len(os.listdir(tmp_path)) < 2:  # each worker has written its pid: both are in their long item
            assert time.monotonic() < deadline
            time.sleep(0.02)
        raise OSError("the parent's own work failed")

    def pid_to_file(x: int) -> int:
        (tmp_path / f"{os.getpid()}").touch()
        time.sleep(60)
        return x

    start = time.monotonic()
    with pytest.raises(OSError, match="parent's own work"):
        list(map_in_workers(pid_to_file, [0, 1], 2, while_waiting=fail_once_both_workers_run))
    _wait_until_gone({int(name) for name in os.listdir(tmp_path)})
    assert time.monotonic() - start < 30.0  # nobody waited for the 60 s sleeps


class _PicklesButDoesNotLoad(Exception):
    def __init__(self, a, b):  # the default pickling passes the message alone back: loading it fails
        super().__init__(f"{a} and {b}")


def _raise_one_way_picklable(x: int) -> int:
    raise _PicklesButDoesNotLoad(x, "back")


def test_an_exception_that_pickles_but_cannot_be_read_back_becomes_a_worker_error_with_its_text():
    with pytest.raises(WorkerError, match=r"_PicklesButDoesNotLoad: [01] and back"):
        list(map_in_workers(_raise_one_way_picklable, [0, 1], 2))
