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
from typing import Any

import numpy as np

from wip_pin.atomic import atomic_output
from wip_pin.exceptions import TrajectoryFileError, WipError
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
    if n > 1 and np.any(np.diff(time) <= 0):
        raise TrajectoryFileError(source, "'time' is not strictly increasing")


def save_trajectory(trajectory: Trajectory, path: str | Path) -> None:
    """Write ``trajectory`` to ``path`` (``.npz``), atomically."""
    params_toml = trajectory.params.to_toml() if trajectory.params is not None else ""
    payload: dict[str, Any] = {name: np.asarray(getattr(trajectory, name), dtype=float) for name in _ARRAYS}
    with atomic_output(path) as stream:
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


def _scalar(contents: dict[str, np.ndarray], key: str, kind: type, source: str) -> Any:
    """Entry ``key`` of a loaded npz as a Python str, int or float, or :class:`TrajectoryFileError`."""
    value = np.asarray(contents[key])
    expected = {str: "U", int: "iu", float: "fiu"}[kind]
    if value.shape != () or value.dtype.kind not in expected:
        raise TrajectoryFileError(
            source, f"entry '{key}' is a {value.dtype} array of shape {value.shape}: expected one {kind.__name__}"
        )
    return kind(value)


def load_trajectory(path: str | Path) -> Trajectory:
    """Read a trajectory written by :func:`save_trajectory`.

    Raises:
        TrajectoryFileError: When the file is missing, not an npz, truncated,
            of another format or version, or inconsistent.
    """
    path = Path(path)
    source = str(path)
    if path.is_dir():
        raise TrajectoryFileError(source, "is a directory, expected a trajectory file (.npz)")
    if not path.is_file():
        raise TrajectoryFileError(source, "no such trajectory file")
    try:
        if not zipfile.is_zipfile(path):
            raise TrajectoryFileError(source, "not a .npz file (not a zip archive; truncated, or another kind of file)")
        with np.load(path, allow_pickle=False) as npz:
            contents = {key: npz[key] for key in npz.files}
    except (zipfile.BadZipFile, EOFError, zlib.error, NotImplementedError) as exc:  # corrupt archive or data
        raise TrajectoryFileError(source, f"not a readable .npz file (truncated or corrupt: {exc})") from None
    except (OSError, ValueError) as exc:
        raise TrajectoryFileError(source, f"not a wip_pin trajectory (.npz) file: {exc}") from None
    except Exception as exc:  # numpy's .npy header parser raises TokenError, SyntaxError... on corrupt bytes
        raise TrajectoryFileError(source, f"not a readable .npz file (corrupt: {type(exc).__name__}: {exc})") from None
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
    except WipError as exc:
        raise TrajectoryFileError(source, f"invalid robot parameters inside: {exc}") from None
    if not isinstance(metadata, dict):
        raise TrajectoryFileError(source, f"'metadata_json' holds a JSON {type(metadata).__name__}: expected an object")
    gravity = _scalar(contents, "gravity", float, source)
    if not (math.isfinite(gravity) and gravity > 0):
        raise TrajectoryFileError(source, f"gravity {gravity!r}: expected a positive number")
    return Trajectory(
        **{k: np.array(contents[k], dtype=float) for k in _ARRAYS},
        urdf=_scalar(contents, "urdf", str, source),
        params=params,
        gravity=gravity,
        metadata=metadata,
    )
