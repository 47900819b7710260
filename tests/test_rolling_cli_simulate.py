"""``wip-pin rolling --simulate``: a run of any wheeled URDF, written for ``wip-pin replay``, and its errors.

The run's file is checked against computations that do not use the engine:
the differential-drive kinematics of the cart's wheels, its energy from
Pinocchio's own energy functions, and the page that ``wip-pin replay --html``
writes, in Chromium, against Pinocchio's placements of the run's q.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers.browser import launch_chromium, open_page
from helpers.cli_errors import assert_one_line_error

from wip_pin.cli import main

ROBOTS = Path(__file__).parent / "robots"
CART = ROBOTS / "cart.urdf"
#: The cart's wheel radius and track [m] (tests/robots/cart.urdf).
RADIUS, TRACK = 0.1, 0.4
#: The kinematics and the energy of the stored run against the exact relations: the run is projected onto
#: the contact manifold every output step and integrated at rtol = atol = 1e-12 [-].
RUN_ROUNDING = 1e-9
#: The animation stores single-precision floats (2^-24 relative, positions of about a metre) [m].
PAGE_POSE_TOLERANCE = 1e-5
DURATION = 1.0  # [s]

#: The cart with a mast on top: a revolute joint about the rolling direction, an upright 0.5 m pendulum
#: (unstable: it falls over sideways unless held).
MAST = """
  <link name="mast">
    <inertial><origin xyz="0 0 0.5"/><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0"
     izz="0.001"/></inertial>
    <visual><origin xyz="0 0 0.25"/><geometry><box size="0.02 0.02 0.5"/></geometry></visual>
  </link>
  <joint name="mast_joint" type="revolute">
    <parent link="base"/><child link="mast"/><origin xyz="0 0 0.15"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
</robot>"""


def _one_line_error(capsys, *needles: str) -> None:
    assert_one_line_error(capsys.readouterr().err, "rolling", *needles)


@pytest.fixture(scope="module")
def cart_run(tmp_path_factory):
    """A turning cart on a planar root: left wheel at 4 rad/s, right at 6 rad/s (before the projection)."""
    out = tmp_path_factory.mktemp("rolling_run") / "run.npz"
    code = main(
        ["rolling", "--urdf", str(CART), "--root", "planar", "--samples", "3", "--simulate"]
        + ["--velocity", "left_wheel_joint=4", "--velocity", "right_wheel_joint=6"]
        + ["--duration", str(DURATION), "--dt", "0.05", "--out", str(out), "--no-progress"]
    )
    assert code == 0
    return out


def test_the_run_rolls_as_a_differential_drive_and_keeps_its_energy(cart_run):
    with np.load(cart_run) as run:
        t, q, v, urdf, root = run["t"], run["q"], run["v"], str(run["urdf"]), str(run["root"])
        energy = run["energy"]
    assert root == "planar"
    assert urdf == CART.read_text()
    assert t[0] == 0.0 and t[-1] == pytest.approx(DURATION)
    model = pin.buildModelFromXML(urdf, pin.JointModelPlanar())
    data = model.createData()
    left = model.joints[model.getJointId("left_wheel_joint")].idx_v
    right = model.joints[model.getJointId("right_wheel_joint")].idx_v
    forward, lateral, yaw_rate = v[:, 0], v[:, 1], v[:, 2]  # the planar joint's velocity, in its own frame
    scale = np.max(np.abs(v))
    np.testing.assert_allclose(forward, RADIUS * (v[:, left] + v[:, right]) / 2.0, atol=RUN_ROUNDING * scale)
    np.testing.assert_allclose(yaw_rate, RADIUS * (v[:, right] - v[:, left]) / TRACK, atol=RUN_ROUNDING * scale)
    np.testing.assert_allclose(lateral, 0.0, atol=RUN_ROUNDING * scale)
    assert np.all(yaw_rate > 0.0)  # the faster right wheel turns the cart left
    # two wheel rates fix a differential drive's motion: the run starts at exactly the rates given
    assert v[0, left] == pytest.approx(4.0, abs=RUN_ROUNDING) and v[0, right] == pytest.approx(6.0, abs=RUN_ROUNDING)
    kinetic = np.array([pin.computeKineticEnergy(model, data, qk, vk) for qk, vk in zip(q, v, strict=True)])
    potential = np.array([pin.computePotentialEnergy(model, data, qk) for qk in q])
    np.testing.assert_allclose(kinetic + potential, energy, rtol=RUN_ROUNDING)
    assert np.max(np.abs(energy - energy[0])) <= RUN_ROUNDING * abs(energy[0])


def test_replay_html_plays_the_run_where_pinocchio_puts_the_robot(cart_run, tmp_path, capsys):
    html = tmp_path / "cart.html"
    assert main(["replay", str(cart_run), "--html", str(html)]) == 0
    assert "wrote" in capsys.readouterr().err
    with np.load(cart_run) as run:
        t, q, urdf = run["t"], run["q"], str(run["urdf"])
    model = pin.buildModelFromXML(urdf, pin.JointModelPlanar())
    data = model.createData()
    k = int(np.argmin(np.abs(t - 0.5)))
    pin.forwardKinematics(model, data, q[k])
    base = data.oMi[model.getJointId("root_joint")].act(np.array([0.0, 0.0, 0.1]))  # the box's centre
    with launch_chromium() as browser:
        page = open_page(browser, html.as_uri())
        assert page.evaluate("viewer.animator.duration") == pytest.approx(DURATION)
        page.evaluate(f"viewer.animator.play(); viewer.animator.pause(); viewer.animator.seek({t[k]})")
        node = page.evaluate(
            """() => { const o = viewer.scene_tree.find(['meshcat', 'pinocchio', 'visuals', 'base_0']).object;
            return [o.position.x, o.position.y, o.position.z]; }"""
        )
        np.testing.assert_allclose(node, base, atol=PAGE_POSE_TOLERANCE)  # the position the mixer sets on seek
        page.context.close()


def _mast_cart(tmp_path) -> Path:
    path = tmp_path / "mast_cart.urdf"
    path.write_text(CART.read_text().replace("</robot>", MAST))
    return path


def _largest_mast_angle(path: Path) -> float:
    with np.load(path) as run:
        q, urdf = run["q"], str(run["urdf"])
    model = pin.buildModelFromXML(urdf, pin.JointModelPlanar())
    return float(np.max(np.abs(q[:, model.joints[model.getJointId("mast_joint")].idx_q])))


def test_torque_hold_keeps_the_non_wheel_joints_where_they_started(tmp_path, capsys):
    """An upright mast knocked at 0.5 rad/s falls over without torque and stays up when held."""
    urdf = _mast_cart(tmp_path)
    common = ["rolling", "--urdf", str(urdf), "--root", "planar", "--samples", "2", "--simulate", "--no-progress"]
    common += ["--velocity", "mast_joint=0.5", "--duration", "1.5", "--dt", "0.05"]
    free, held = tmp_path / "free.npz", tmp_path / "held.npz"
    assert main([*common, "--out", str(free)]) == 0
    # a planar root keeps the wheels at their height: it carries the weight, no wheel has a normal force
    assert "normal forces: none" in capsys.readouterr().out
    assert main([*common, "--torque", "hold", "--out", str(held)]) == 0
    assert _largest_mast_angle(free) > 1.0  # the inverted pendulum falls (its rate sqrt(g / l) is ~4.4/s)
    # held at 5 Hz, critically damped: the knock moves it by about 0.5 / (e * 2 pi * 5) = 0.006 rad
    assert _largest_mast_angle(held) < 0.05


@pytest.mark.parametrize(
    ("extra", "needles"),
    [
        (["--out", "run.npz"], ["'--out'", "--simulate"]),
        (["--torque", "hold"], ["'--torque'", "--simulate"]),
        (["--simulate", "--duration", "nan"], ["'--duration'", "positive"]),
        (["--simulate", "--dt", "0"], ["'--dt'", "positive"]),
        (["--simulate", "--duration", "0.1", "--dt", "0.5"], ["'--dt'", "at most the duration"]),
        (["--simulate", "--velocity", "nothing=1"], ["'--velocity'", "left_wheel_joint"]),
        (["--simulate", "--velocity", "left_wheel_joint=fast"], ["'--velocity'", "finite number"]),
        (["--simulate", "--root-velocity", "1,2"], ["'--root-velocity'", "3 comma-separated"]),
        (["--simulate", "--torque", "hold"], ["'--torque'", "joints other than its root and wheels"]),
    ],
)
def test_bad_simulation_options_are_one_line_errors(extra, needles, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = main(["rolling", "--urdf", str(CART), "--root", "planar", "--samples", "2", *extra])
    assert code == 2
    _one_line_error(capsys, *needles)
    assert list(tmp_path.iterdir()) == []  # nothing written
    assert capsys.readouterr().out == ""  # refused before any report


#: One triangle, in ASCII STL: a mesh that Pinocchio's loader (assimp) reads.
TRIANGLE_STL = """solid triangle
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 0.3 0 0
  vertex 0 0.3 0
 endloop
endfacet
endsolid triangle
"""


def test_replay_finds_package_meshes_in_the_package_dir_it_is_given(cart_run, tmp_path, capsys):
    """A run stores its URDF's text, not its meshes: replay looks for package:// meshes where it is told."""
    mesh_dir = tmp_path / "packages" / "cart_meshes" / "meshes"
    mesh_dir.mkdir(parents=True)
    (mesh_dir / "triangle.stl").write_text(TRIANGLE_STL)
    with np.load(cart_run) as stored:
        arrays = {key: stored[key] for key in stored.files}
    box = '<geometry><box size="0.3 0.3 0.1"/></geometry>'
    assert box in str(arrays["urdf"])
    mesh = '<geometry><mesh filename="package://cart_meshes/meshes/triangle.stl"/></geometry>'
    arrays["urdf"] = np.array(str(arrays["urdf"]).replace(box, mesh))
    run = tmp_path / "meshed.npz"
    np.savez(run, **arrays)
    html = tmp_path / "meshed.html"
    assert main(["replay", str(run), "--html", str(html)]) == 2
    assert_one_line_error(capsys.readouterr().err, "replay", "triangle.stl", "--package-dir")
    assert not html.exists()
    assert main(["replay", str(run), "--html", str(html), "--package-dir", str(tmp_path / "packages")]) == 0
    assert html.stat().st_size > 0
