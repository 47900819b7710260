"""Bounded memory and all-or-none outputs, in-process: the check's streamed states, simulate's staged writes, meshes.

The hostile corpus itself runs as real processes in ``test_hostile_inputs.py``.
"""

from __future__ import annotations

import errno
import math

import numpy as np
import pytest
from bad_inputs.hostile_files import robot_text

import wip_pin
import wip_pin.paper.check as check_module
from wip_pin.atomic import TEMP_PREFIX
from wip_pin.cli import main
from wip_pin.paper import REGISTRY, run_check
from wip_pin.paper.truth.sample import PITCH_RANGE, sample_states
from wip_pin.viewer.scene import build_visual_model

#: An ASCII STL of one triangle: the smallest mesh Pinocchio loads.
TRIANGLE_STL = (
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\nvertex 0 0.1 0\n"
    "endloop\nendfacet\nendsolid t\n"
)

#: Relative difference allowed between a residual computed in chunks of 7 states and in one chunk [-]:
#: the same numbers through vectorised numpy in other batch sizes agree to a few roundings.
CHUNKING_TOLERANCE = 1e-12


def sequential_sample(n: int, seed: int) -> dict[str, np.ndarray]:
    """The reference: the whole sample drawn in one pass, field after field (the check's sampling before streaming)."""
    rng = np.random.default_rng(seed)
    return dict(
        x=rng.uniform(-2.0, 2.0, n),
        y=rng.uniform(-2.0, 2.0, n),
        theta=rng.uniform(-math.pi, math.pi, n),
        alpha=rng.uniform(-PITCH_RANGE, PITCH_RANGE, n),
        phi_left=rng.uniform(-math.pi, math.pi, n),
        phi_right=rng.uniform(-math.pi, math.pi, n),
        nu=rng.uniform(-1.0, 1.0, (n, 3)),
        v_free=rng.uniform(-1.0, 1.0, (n, 6)),
        w_free=rng.uniform(-1.0, 1.0, (n, 5)),
        tau=rng.uniform(-1.0, 1.0, (n, 2)),
        group=np.column_stack([rng.uniform(-2.0, 2.0, (n, 2)), rng.uniform(-math.pi, math.pi, (n, 2))]),
    )


@pytest.mark.parametrize(("start", "stop"), [(0, 53), (0, 1), (17, 18), (20, 53), (52, 53)])
def test_a_slice_of_the_sample_drawn_alone_is_exactly_those_rows(start, stop):
    reference = sequential_sample(53, seed=11)
    part = sample_states(53, 11, start, stop)
    for name, values in reference.items():
        assert np.array_equal(getattr(part, name), values[start:stop]), name


def test_the_check_holds_one_chunk_of_states_at_a_time_and_gives_the_same_residuals(monkeypatch):
    entries = REGISTRY.entries[:6]
    whole = run_check(wip_pin.WipParameters.default(), states=40, seed=3, entries=entries, units=False)
    drawn = []

    def spy(n, seed, start=0, stop=None):
        drawn.append((stop if stop is not None else n) - start)
        return sample_states(n, seed, start, stop)

    monkeypatch.setattr(check_module, "CHUNK_STATES", 7)
    monkeypatch.setattr(check_module, "sample_states", spy)
    # in this process (jobs=1), where the spy sees every draw; workers hold one chunk each the same way
    chunked = run_check(wip_pin.WipParameters.default(), states=40, seed=3, entries=entries, units=False, jobs=1)
    assert drawn == [7, 7, 7, 7, 7, 5]  # never more than a chunk in memory
    for a, b in zip(whole.results, chunked.results, strict=True):
        for ra, rb in zip(a.readings, b.readings, strict=True):
            assert math.isclose(ra.max_rel_residual, rb.max_rel_residual, rel_tol=CHUNKING_TOLERANCE, abs_tol=1e-300)
            assert ra.verdict == rb.verdict


def test_a_count_past_the_maximum_is_refused_before_any_work():
    with pytest.raises(wip_pin.StateError, match="at most 10000000"):
        run_check(wip_pin.WipParameters.default(), states=check_module.MAX_STATES + 1)


def test_a_late_failure_leaves_every_output_as_it_was(tmp_path, capfd, monkeypatch):
    import matplotlib.figure

    outputs = {name: tmp_path / name for name in ("run.npz", "run.png", "run.html")}
    for path in outputs.values():
        path.write_bytes(b"previous\n")

    def disk_full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", disk_full)
    argv = ["simulate", "--duration", "0.05", "--no-crosscheck"]
    argv += ["--out", str(outputs["run.npz"]), "--plot", str(outputs["run.png"]), "--html", str(outputs["run.html"])]
    assert main(argv) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "No space left on device" in err[0], err
    assert all(path.read_bytes() == b"previous\n" for path in outputs.values())  # the .npz was not replaced
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(outputs)  # and no temporary file is left
    assert not any(p.name.startswith(TEMP_PREFIX) for p in tmp_path.iterdir())


def test_meshes_are_found_by_the_export_and_replay_as_by_loading(tmp_path, capfd):
    package = tmp_path / "pkg" / "wip_description" / "meshes"
    package.mkdir(parents=True)
    (package / "body.stl").write_text(TRIANGLE_STL)
    box = '<geometry><box size="0.1 0.16 0.3"/></geometry>'
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(
        robot_text().replace(
            box, '<geometry><mesh filename="package://wip_description/meshes/body.stl"/></geometry>', 1
        )
    )
    run, page = tmp_path / "run.npz", tmp_path / "run.html"
    argv = ["simulate", "--urdf", str(urdf), "--package-dir", str(tmp_path / "pkg"), "--duration", "0.05"]
    assert main([*argv, "--no-crosscheck", "--out", str(run), "--html", str(page)]) == 0
    assert page.is_file() and run.is_file()
    wip = wip_pin.load_wip(urdf, package_dirs=[tmp_path / "pkg"])
    visuals = build_visual_model(wip)  # with the directories the loading used, as the export does
    assert any(g.meshPath.endswith("body.stl") for g in visuals.geometryObjects)
    replay = tmp_path / "replay.html"
    assert main(["replay", str(run), "--html", str(replay)]) == 2  # the stored robot's package is not known
    assert "--package-dir DIR" in capfd.readouterr().err
    assert main(["replay", str(run), "--package-dir", str(tmp_path / "pkg"), "--html", str(replay)]) == 0
    assert replay.stat().st_size > 0
