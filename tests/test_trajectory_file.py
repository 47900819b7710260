"""The .npz trajectory format: round trip and refusal of bad files."""

import numpy as np
import pytest

import wip_pin
from wip_pin.simulation.trajectory import Trajectory, load_trajectory, save_trajectory


def small_trajectory(n=5):
    params = wip_pin.WipParameters.default()
    wip = wip_pin.load_wip(params)
    q = np.array([wip.configuration(x=0.1 * k) for k in range(n)])
    return Trajectory(
        time=np.linspace(0.0, 1.0, n),
        q=q,
        q_paper=np.array([wip_pin.paper_configuration(wip.layout, qk) for qk in q]),
        nu=np.zeros((n, 3)),
        tau=np.zeros((n, 2)),
        energy=np.ones(n),
        momenta=np.zeros((n, 2)),
        constraint_residual=np.zeros(n),
        urdf=wip.urdf,
        params=params,
        gravity=params.gravity,
        metadata={"integrator": "test"},
    )


def test_round_trip(tmp_path):
    trajectory = small_trajectory()
    path = tmp_path / "run.npz"
    save_trajectory(trajectory, path)
    loaded = load_trajectory(path)
    for name in ("time", "q", "q_paper", "nu", "tau", "energy", "momenta", "constraint_residual"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(trajectory, name))
    assert loaded.urdf == trajectory.urdf and loaded.params == trajectory.params
    assert loaded.metadata == {"integrator": "test"}


def test_truncated_and_foreign_files(tmp_path):
    path = tmp_path / "run.npz"
    save_trajectory(small_trajectory(), path)
    data = path.read_bytes()
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(data[: len(data) // 2])
    with pytest.raises(wip_pin.TrajectoryFileError, match="truncated"):
        load_trajectory(truncated)
    text = tmp_path / "text.npz"
    text.write_text("hello")
    with pytest.raises(wip_pin.TrajectoryFileError):
        load_trajectory(text)
    other = tmp_path / "other.npz"
    np.savez(other, x=np.zeros(3))
    with pytest.raises(wip_pin.TrajectoryFileError, match="not a wip_pin trajectory"):
        load_trajectory(other)
    with pytest.raises(wip_pin.TrajectoryFileError, match="no such"):
        load_trajectory(tmp_path / "missing.npz")


def test_nan_is_refused():
    trajectory = small_trajectory()
    energy = trajectory.energy.copy()
    energy[2] = np.nan
    with pytest.raises(wip_pin.TrajectoryFileError, match="non-finite"):
        Trajectory(**{**trajectory.__dict__, "energy": energy})
