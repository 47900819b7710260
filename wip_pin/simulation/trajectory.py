"""Trajectories of the WIP and their ``.npz`` file format.

A :class:`Trajectory` holds one run sampled at N instants. Its ``.npz`` file
(written with :func:`save_trajectory`, read with :func:`load_trajectory`,
never with pickles) holds:

=====================  ===========  ===============================================
key                    shape        meaning
=====================  ===========  ===============================================
``format``             ()           the string ``wip_pin.simulation.trajectory``
``format_version``     ()           1
``time``               (N,)         time [s], increasing
``q``                  (N, nq)      Pinocchio configuration (see wip_pin.engine.coordinates)
``q_paper``            (N, 6)       (x, y, theta, alpha, phi1, phi2), wheel angles
                                    relative to the body, angles wrapped
``nu``                 (N, 3)       (alpha_dot [rad/s], v [m/s], theta_dot [rad/s])
``tau``                (N, 2)       motor torques (left, right) [N m]
``energy``             (N,)         mechanical energy [J]
``momenta``            (N, 2)       nonholonomic momenta (p1, p2) [kg m^2/s]
``constraint_residual`` (N,)        largest contact-point speed [m/s]
``urdf``               ()           the robot's URDF text (replay needs nothing else)
``params_toml``        ()           WipParameters as TOML, or "" if not expressible
``gravity``            ()           g [m/s^2]
``metadata_json``      ()           JSON object: integrator, dt, controller, events...
=====================  ===========  ===============================================
"""

from __future__ import annotations

import json
import math
import tomllib
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from wip_pin.atomic import atomic_output
from wip_pin.exceptions import OutputError, TrajectoryFileError, WipError
from wip_pin.input_files import TRAJECTORY_SIZE_LIMIT, URDF_SIZE_LIMIT, open_regular_file
from wip_pin.robot.parameters import WipParameters

FORMAT_NAME = "wip_pin.simulation.trajectory"
FORMAT_VERSION = 1

_ARRAYS = {
    "time": 1,
    "q": 2,
    "q_paper": 2,
    "nu": 2,
    "tau": 2,
    "energy": 1,
    "momenta": 2,
    "constraint_residual": 1,
}
_WIDTHS = {"q_paper": 6, "nu": 3, "tau": 2, "momenta": 2}

#: Largest total size of a trajectory file's arrays once decompressed [bytes].
#: The longest run simulate allows (10^6 steps, 26 numbers a sample) holds
#: about 210 MB; the bound keeps a zip bomb from reaching memory.
TRAJECTORY_DATA_LIMIT = 512 * 1024 * 1024

#: Largest text entry (urdf, params_toml, metadata_json) once decompressed
#: [bytes]: numpy stores text as 4 bytes a character, and a URDF is at most
#: 16 MiB (wip_pin.input_files.URDF_SIZE_LIMIT).
TEXT_ENTRY_LIMIT = 4 * URDF_SIZE_LIMIT

#: Most members a trajectory file may have: it has 16.
MAX_MEMBERS = 64

#: Largest zip central directory read [bytes] (16 members take about 1.5 kB).
CENTRAL_DIRECTORY_LIMIT = 1024 * 1024

#: Largest magnitude of a number in a trajectory's arrays: no physical run
#: comes near it, and squares or differences of larger numbers overflow the
#: replay's arithmetic.
VALUE_LIMIT = 1e15

_TEXT_ENTRIES = ("format", "urdf", "params_toml", "metadata_json")


@dataclass(frozen=True)
class Trajectory:
    """One run of the WIP, sampled at N instants (see the module docstring for units).

    Attributes:
        time: (N,) [s].
        q: (N, nq) Pinocchio configurations.
        q_paper: (N, 6) paper coordinates, wheel angles relative to the body.
        nu: (N, 3) reduced velocities (alpha_dot, v, theta_dot).
        tau: (N, 2) motor torques (left, right) [N m].
        energy: (N,) mechanical energy [J].
        momenta: (N, 2) nonholonomic momenta (p1, p2).
        constraint_residual: (N,) largest contact-point speed [m/s].
        urdf: URDF text of the robot.
        params: The robot's parameters, or None when not expressible.
        gravity: g [m/s^2].
        metadata: Free-form JSON-serialisable facts about the run.
    """

    time: np.ndarray
    q: np.ndarray
    q_paper: np.ndarray
    nu: np.ndarray
    tau: np.ndarray
    energy: np.ndarray
    momenta: np.ndarray
    constraint_residual: np.ndarray
    urdf: str
    params: WipParameters | None
    gravity: float
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_trajectory_arrays({name: getattr(self, name) for name in _ARRAYS}, "<Trajectory>")

    def __len__(self) -> int:
        return int(self.time.shape[0])

    @property
    def duration(self) -> float:
        """Last time minus first time [s]."""
        return float(self.time[-1] - self.time[0])


def check_trajectory_arrays(arrays: dict[str, np.ndarray], source: str) -> None:
    """Raise :class:`TrajectoryFileError` unless the arrays form a trajectory."""
    time = np.asarray(arrays["time"])
    if time.ndim != 1 or time.shape[0] < 1:
        raise TrajectoryFileError(source, f"'time' has shape {time.shape}: expected (N,) with N >= 1")
    n = time.shape[0]
    for name, ndim in _ARRAYS.items():
        value = np.asarray(arrays[name])
        if value.ndim != ndim or value.shape[0] != n:
            raise TrajectoryFileError(source, f"'{name}' has shape {value.shape}: expected {n} rows")
        if name in _WIDTHS and value.shape[1] != _WIDTHS[name]:
            raise TrajectoryFileError(source, f"'{name}' has {value.shape[1]} columns: expected {_WIDTHS[name]}")
        if not np.issubdtype(value.dtype, np.floating) or not np.all(np.isfinite(value)):
            raise TrajectoryFileError(source, f"'{name}' holds non-finite or non-float values")
        if value.size and float(np.max(np.abs(value))) > VALUE_LIMIT:
            raise TrajectoryFileError(
                source, f"'{name}' holds {float(np.max(np.abs(value))):.3g}: expected magnitudes below {VALUE_LIMIT:g}"
            )
    if n > 1 and np.any(np.diff(time) <= 0):
        raise TrajectoryFileError(source, "'time' is not strictly increasing")


#: Columns of the CSV export, in order: time, the paper coordinates, the
#: reduced velocities, torques, energy, momenta and contact-point speed.
CSV_COLUMNS = (
    "time",
    *("x", "y", "theta", "alpha", "phi1", "phi2"),
    *("alpha_dot", "v", "theta_dot"),
    *("tau_left", "tau_right"),
    "energy",
    *("p1", "p2"),
    "constraint_residual",
)

#: File extensions :func:`save_trajectory` writes, and in which format.
TRAJECTORY_FORMATS = {".npz": "npz", ".csv": "csv"}


def trajectory_format(path: str | Path) -> str:
    """``npz`` or ``csv`` from the extension of ``path``.

    Raises:
        OutputError: For any other extension (a file is never written in a
            format its name does not say).
    """
    suffix = Path(path).suffix.lower()
    if suffix not in TRAJECTORY_FORMATS:
        raise OutputError(
            str(path), f"extension '{suffix}' is not a trajectory format: use .npz (replayable) or .csv (samples)"
        )
    return TRAJECTORY_FORMATS[suffix]


def write_trajectory(trajectory: Trajectory, stream: BinaryIO, file_format: str = "npz") -> None:
    """Write ``trajectory`` to a binary stream as ``npz`` (the full file) or ``csv`` (its samples only).

    The CSV holds one row a sample with the columns of :data:`CSV_COLUMNS`
    (SI units, 17 significant digits: exact round trip); it cannot be
    replayed (it has no robot).
    """
    if file_format == "csv":
        table = np.column_stack(
            [
                trajectory.time,
                trajectory.q_paper,
                trajectory.nu,
                trajectory.tau,
                trajectory.energy,
                trajectory.momenta,
                trajectory.constraint_residual,
            ]
        )
        np.savetxt(stream, table, fmt="%.17g", delimiter=",", header=",".join(CSV_COLUMNS), comments="")
        return
    params_toml = trajectory.params.to_toml() if trajectory.params is not None else ""
    payload: dict[str, Any] = {name: np.asarray(getattr(trajectory, name), dtype=float) for name in _ARRAYS}
    np.savez_compressed(
        stream,
        format=np.array(FORMAT_NAME),
        format_version=np.array(FORMAT_VERSION),
        urdf=np.array(trajectory.urdf),
        params_toml=np.array(params_toml),
        gravity=np.array(float(trajectory.gravity)),
        metadata_json=np.array(json.dumps(trajectory.metadata, sort_keys=True)),
        **payload,
    )


def save_trajectory(trajectory: Trajectory, path: str | Path) -> None:
    """Write ``trajectory`` to ``path``, atomically: ``.npz`` (replayable) or ``.csv`` (the samples).

    Raises:
        OutputError: For another extension, or when the file cannot be written.
    """
    file_format = trajectory_format(path)
    with atomic_output(path) as stream:
        write_trajectory(trajectory, stream, file_format)


def _scalar(contents: dict[str, np.ndarray], key: str, kind: type, source: str) -> Any:
    """Entry ``key`` of a loaded npz as a Python str, int or float, or :class:`TrajectoryFileError`."""
    value = np.asarray(contents[key])
    expected = {str: "U", int: "iu", float: "fiu"}[kind]
    if value.shape != () or value.dtype.kind not in expected:
        raise TrajectoryFileError(
            source, f"entry '{key}' is a {value.dtype} array of shape {value.shape}: expected one {kind.__name__}"
        )
    return kind(value)


def _check_directory_of_archive(stream, source: str) -> None:
    """Refuse a zip whose central directory is larger than a trajectory's before it is read."""
    try:
        end = zipfile._EndRecData(stream)  # type: ignore[attr-defined]  # the directory's end record, as ZipFile reads it
    except OSError:
        end = None
    if not end:
        raise TrajectoryFileError(source, "not a .npz file (not a zip archive; truncated, or another kind of file)")
    entries, size = end[getattr(zipfile, "_ECD_ENTRIES_TOTAL", 4)], end[getattr(zipfile, "_ECD_SIZE", 5)]
    if entries > MAX_MEMBERS or size > CENTRAL_DIRECTORY_LIMIT:
        raise TrajectoryFileError(
            source, f"holds {entries} members ({size} bytes of directory): a trajectory has at most {MAX_MEMBERS}"
        )
    stream.seek(0)


def _read_member(archive: zipfile.ZipFile, info: zipfile.ZipInfo, source: str) -> np.ndarray:
    """One ``.npy`` member, its header checked against its declared size before its data is read."""
    key = info.filename[: -len(".npy")]
    with archive.open(info) as member:
        version = np.lib.format.read_magic(member)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(member)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(member)
        else:
            raise TrajectoryFileError(source, f"entry '{key}' is a .npy of version {version}: expected 1.0 or 2.0")
        if dtype.hasobject or dtype.kind not in "biufcU":
            raise TrajectoryFileError(source, f"entry '{key}' holds {dtype} values: expected numbers or text")
        count = math.prod(shape)
        expected = count * dtype.itemsize
        if member.tell() + expected != info.file_size:
            raise TrajectoryFileError(
                source,
                f"entry '{key}' declares shape {shape} of {dtype} ({expected} bytes) but holds "
                f"{info.file_size - member.tell()} bytes",
            )
        data = member.read(expected)
    if len(data) != expected:
        raise TrajectoryFileError(source, f"entry '{key}' is truncated")
    return np.frombuffer(data, dtype=dtype, count=count).reshape(shape, order="F" if fortran else "C")


def read_npz_arrays(path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of a ``.npz`` file, every size checked before anything is decompressed.

    Raises:
        TrajectoryFileError: When the file is not a regular file, too large,
            not a zip of ``.npy`` members, or a member is larger than a
            trajectory's, lies about its size, or is corrupt.
    """
    source = str(path)
    stream, _ = open_regular_file(
        path, TRAJECTORY_SIZE_LIMIT, "a trajectory file (.npz)", TrajectoryFileError, "no such trajectory file"
    )
    with stream:
        _check_directory_of_archive(stream, source)
        try:
            with zipfile.ZipFile(stream) as archive:
                infos = archive.infolist()
                total = 0
                for info in infos:
                    if not info.filename.endswith(".npy") or info.is_dir():
                        raise TrajectoryFileError(
                            source, f"member '{info.filename}' is not a .npy array: not a wip_pin trajectory"
                        )
                    if info.compress_type not in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED):
                        raise TrajectoryFileError(
                            source,
                            f"member '{info.filename}' uses compression {info.compress_type}: numpy writes "
                            "stored or deflated members only",
                        )
                    key = info.filename[: -len(".npy")]
                    limit = TEXT_ENTRY_LIMIT if key in _TEXT_ENTRIES else TRAJECTORY_DATA_LIMIT
                    total += info.file_size
                    if info.file_size > limit or total > TRAJECTORY_DATA_LIMIT:
                        raise TrajectoryFileError(
                            source,
                            f"entry '{key}' decompresses to {info.file_size} bytes ({total} in all): a trajectory "
                            f"holds at most {limit} bytes in one entry and {TRAJECTORY_DATA_LIMIT} in all",
                        )
                return {info.filename[: -len(".npy")]: _read_member(archive, info, source) for info in infos}
        except TrajectoryFileError:
            raise
        except (zipfile.BadZipFile, EOFError, zlib.error, NotImplementedError) as exc:  # corrupt archive or data
            raise TrajectoryFileError(source, f"not a readable .npz file (truncated or corrupt: {exc})") from None
        except (OSError, ValueError, SyntaxError) as exc:  # numpy's header parser: ValueError, SyntaxError...
            raise TrajectoryFileError(source, f"not a readable .npz file (corrupt .npy header: {exc})") from None


def load_trajectory(path: str | Path) -> Trajectory:
    """Read a trajectory written by :func:`save_trajectory`.

    Raises:
        TrajectoryFileError: When the file is missing, not an npz, truncated,
            of another format or version, or inconsistent.
    """
    path = Path(path)
    source = str(path)
    contents = read_npz_arrays(path)
    if "format" not in contents or _scalar(contents, "format", str, source) != FORMAT_NAME:
        raise TrajectoryFileError(source, f"not a wip_pin trajectory: no format '{FORMAT_NAME}' entry")
    version = _scalar(contents, "format_version", int, source) if "format_version" in contents else -1
    if version != FORMAT_VERSION:
        raise TrajectoryFileError(source, f"format version {version}: this wip_pin reads version {FORMAT_VERSION}")
    missing = [k for k in (*_ARRAYS, "urdf", "params_toml", "gravity", "metadata_json") if k not in contents]
    if missing:
        raise TrajectoryFileError(source, f"missing entries: {', '.join(missing)}")
    check_trajectory_arrays({k: contents[k] for k in _ARRAYS}, source)
    params_toml = _scalar(contents, "params_toml", str, source)
    try:
        params = WipParameters.from_dict(tomllib.loads(params_toml)) if params_toml else None
        metadata = json.loads(_scalar(contents, "metadata_json", str, source))
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise TrajectoryFileError(source, f"corrupt robot parameters or metadata: {exc}") from None
    except RecursionError:
        raise TrajectoryFileError(source, "corrupt robot parameters or metadata: nested too deeply") from None
    except ValueError as exc:  # an integer of more digits than Python converts
        raise TrajectoryFileError(source, f"corrupt robot parameters or metadata: {exc}") from None
    except WipError as exc:
        raise TrajectoryFileError(source, f"invalid robot parameters inside: {exc}") from None
    if not isinstance(metadata, dict):
        raise TrajectoryFileError(source, f"'metadata_json' holds a JSON {type(metadata).__name__}: expected an object")
    urdf = _scalar(contents, "urdf", str, source)
    if "<robot" not in urdf:
        raise TrajectoryFileError(
            source, "entry 'urdf' holds no URDF text: a trajectory stores its robot's URDF itself, never a file name"
        )
    gravity = _scalar(contents, "gravity", float, source)
    if not (math.isfinite(gravity) and gravity > 0):
        raise TrajectoryFileError(source, f"gravity {gravity!r}: expected a positive number")
    return Trajectory(
        **{k: np.array(contents[k], dtype=float) for k in _ARRAYS},
        urdf=urdf,
        params=params,
        gravity=gravity,
        metadata=metadata,
    )
