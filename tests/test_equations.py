"""wip-pin check --equations: the user's own equations, checked like the paper's."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import wip_pin
from wip_pin.cli import main
from wip_pin.equations.check import run_equations_check
from wip_pin.equations.loader import EquationFileError, load_equation_file

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples" / "equations"
STATES = 300


def check(path, states=STATES):
    return run_equations_check(load_equation_file(str(path)), wip_pin.WipParameters.default(), states=states)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_paper_case2_file_holds_everywhere(capsys):
    code, out, _ = run(capsys, "check", "--equations", str(EXAMPLES / "paper_case2.py"), "--states", str(STATES))
    assert code == 0, out
    report = check(EXAMPLES / "paper_case2.py")
    assert len(report.results) >= 15
    assert all(r.verdict == "holds" for r in report.results)
    assert all(r.dimensionally_consistent for r in report.results)
    kinds = {r.statement.kind for r in report.results}
    assert kinds >= {
        "identity",
        "accelerations",
        "momenta",
        "kinetic_energy",
        "lagrangian",
        "mass_matrix",
        "constraint",
        "linear_model",
    }


def test_nxtway_gs_readings_and_diagnosis():
    report = check(EXAMPLES / "nxtway_gs.py")
    theta, psi, phi = (report.result(name) for name in ("theta equation", "psi equation", "phi equation"))
    for result in (theta, psi):
        assert result.verdict == "holds"
        assert {r.wheel_angles for r in result.holds_under} == {"absolute"}
        assert {r.pitch for r in result.holds_under} == {"forward"}
        relative = [value for reading, value in result.readings.items() if reading.wheel_angles == "relative"]
        assert min(relative) > 1e-3  # the mean wheel angle relative to the body gives other equations
    # F_psi = -(tau1 + tau2) is the reaction on the body: without it the psi equation fails
    assert {r.torque for r in psi.holds_under} == {"random"}
    assert phi.verdict == "fails" and not phi.holds_under
    assert "a term is missing: 2*I_Wzz*phi_ddot" in phi.diagnosis
    assert phi.corrected is not None and phi.corrected_max_rel_residual < 1e-12
    pitch_model, yaw_model = report.result("state space (theta, psi)"), report.result("state space (phi)")
    assert {r.wheel_angles for r in pitch_model.holds_under} == {"absolute"}
    assert yaw_model.verdict == "fails"
    assert "B[1][0] =" in yaw_model.diagnosis and "B[1][1] =" in yaw_model.diagnosis
    assert "A[1]" not in yaw_model.diagnosis  # the yaw model's A is right


def test_linear_model_rows_against_the_engines_linearization(default_wip, tmp_path):
    """Pinocchio's row quoted by the diagnosis is the engine's LQR linearization (a second computation)."""
    from wip_pin.simulation.control import linearise_upright

    path = tmp_path / "lqr.py"
    path.write_text(
        "from wip_pin.equations import alpha, alpha_dot, conventions, v, theta_dot, linear_model\n"
        "conventions(torque='reaction')\n"
        "linear_model(A=[[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]], B=[[0, 0]] * 4,\n"
        "             state=[alpha, alpha_dot, v, theta_dot], name='lqr')\n"
        "linear_model(A=[[0, 1], [0, 0]], B=[[0, 0], [0, 0]], state=[alpha, alpha_dot], name='incomplete')\n"
    )
    report = check(path)
    reference = linearise_upright(default_wip)
    diagnosis = report.result("lqr").diagnosis
    for i in (1, 2, 3):
        quoted = diagnosis.split(f"B[{i}][0] = 0 where Pinocchio's is ")[1].split(";")[0]
        assert float(quoted) == pytest.approx(reference.B[i, 0], rel=1e-5)  # quoted to 6 digits
    quoted = diagnosis.split("A[1][0] = 1 where Pinocchio's is ")[1].split(";")[0]
    assert float(quoted) == pytest.approx(reference.A[1, 0], rel=1e-5)
    assert "A[0]" not in diagnosis  # d/dt alpha = alpha_dot is right
    incomplete = report.result("incomplete")
    assert incomplete.verdict == "fails" and "B[1][0] = 0 where" in incomplete.diagnosis


def test_nxtway_yaw_coefficient_is_the_true_yaw_inertia():
    """Second computation of the phi equation's defect: Pinocchio's yaw inertia on D at upright."""
    params = wip_pin.WipParameters.default()
    wip = wip_pin.load_wip(params)
    S = wip.reduced_dynamics.S
    K = S.T @ wip_pin.engine.model.pin.crba(wip.model, wip.data, wip.configuration()) @ S
    d, r = params.track_width, params.wheel_radius
    nxtway = params.wheel_mass * d**2 / 2 + params.body_inertia[2] + params.wheel_inertia_axial * d**2 / (2 * r**2)
    assert K[2, 2] - nxtway == pytest.approx(2 * params.wheel_inertia_diametral, rel=1e-12)


def test_broken_file_reports_every_kind_of_error(capsys):
    path = EXAMPLES / "broken.py"
    code, out, err = run(capsys, "check", "--equations", str(path), "--states", str(STATES))
    assert code == 1
    assert "Traceback" not in out + err
    report = check(path)
    by_line = {r.line: r for r in report.results}
    lines = path.read_text().splitlines()

    def line_of(text):
        return next(i + 1 for i, line in enumerate(lines) if text in line)

    expected = {
        line_of("psi,  # unknown symbol"): ("unknown symbol", "'psi'"),
        line_of('pitch="up"'): ("declaration", "pitch='up'"),
        line_of("2 * ) * r**2"): ("syntax", "SyntaxError"),
        line_of("math.sin(tilt)"): ("declaration", "math.sin"),
        line_of("k = rows[2][0]"): ("exception", "IndexError"),
        line_of("momenta(p2=f"): ("exception", "its definition at line"),
        line_of("alpha_dto"): ("unknown symbol", "did you mean alpha_dot"),
        line_of("mass_matrix([[1, 0, 0], [0, 1, 0]]"): ("declaration", "2 x 3, expected 3 x 3"),
        line_of("sqrt(-1"): ("evaluation", f"NaN or infinite at {STATES} of {STATES}"),
        line_of("m_b * alpha_ddot"): ("declaration", "use on='D'"),
        line_of("dependent speeds"): ("evaluation", "not three independent speeds"),
    }
    for line, (category, text) in expected.items():
        result = by_line[line]
        assert result.verdict == "error" and result.error.category == category, (line, result.error)
        assert text in result.error.message, (line, result.error.message)
    # the file's own frames only, with the file's name as given
    trace = by_line[line_of("math.sin(tilt)")].error.traceback
    package = str(Path(wip_pin.__file__).parent) + "/"  # no frame of the package itself, wherever the clone lies
    assert "yaw_inertia" in trace and package not in trace
    doubled = report.result("rolling, doubled")
    assert doubled.verdict == "fails" and "off by a factor 1/2" in doubled.diagnosis
    assert report.result("pendulum, not an identity").verdict == "fails"
    gravity = report.result("gravity as a number")
    assert gravity.verdict == "holds" and gravity.dimensionally_consistent is False
    assert gravity.units[0].terms[0] == "kg m"  # 9.81 does not scale like g


def test_third_statement_raises_the_others_are_checked(tmp_path):
    path = tmp_path / "eqs.py"
    path.write_text(
        "from wip_pin.equations import identity, v, r, phi1_dot, phi2_dot, theta_dot, d\n"
        "identity(v, r * (phi1_dot + phi2_dot) / 2, name='first')\n"
        "identity(theta_dot, r * (phi2_dot - phi1_dot) / d, name='second')\n"
        "identity(v, [1, 2] + 3, name='third')\n"
        "identity(2 * v, r * (phi1_dot + phi2_dot), name='fourth')\n"
    )
    report = check(path)
    assert [r.verdict for r in report.results] == ["holds", "holds", "error", "holds"]
    third = report.results[2]
    assert third.line == 4 and third.error.category == "exception" and "TypeError" in third.error.message
    assert third.error.traceback.count("line 4") == 1


@pytest.mark.parametrize(
    "setup, message",
    [
        (lambda p: None, "no such file"),
        (lambda p: p.write_text("x = 1\n"), "declares no statement"),
        (lambda p: p.write_bytes(b"\xff\xfe\x00bad"), "not UTF-8"),
        (lambda p: p.mkdir(), "not a regular file"),
    ],
)
def test_unusable_file_exits_2_with_one_line(capsys, tmp_path, setup, message):
    path = tmp_path / "eqs.py"
    setup(path)
    with pytest.raises(EquationFileError, match=message):
        load_equation_file(str(path))
    code, out, err = run(capsys, "check", "--equations", str(path))
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_outputs_never_overwrite_the_equation_file(capsys, tmp_path):
    path = tmp_path / "eqs.py"
    source = "from wip_pin.equations import identity, v\nidentity(v, v)\n"
    path.write_text(source)
    code, _, err = run(capsys, "check", "--equations", str(path), "--json", str(path))
    assert code == 2 and "is an input" in err and path.read_text() == source


def test_json_report_follows_the_schema(capsys, tmp_path):
    import json

    out = tmp_path / "r.json"
    code, _, _ = run(
        capsys, "check", "--equations", str(EXAMPLES / "nxtway_gs.py"), "--states", "200", "--json", str(out)
    )
    assert code == 1
    document = json.loads(out.read_text())
    assert document["schema_version"] == 1 and document["holds_tolerance"] == 1e-9
    entry = next(e for e in document["entries"] if e["id"] == "phi equation")
    assert entry["verdict"] == "fails" and entry["corrected"] and entry["line"] == 29
    assert {"track", "wheel_angles", "torque", "pitch", "wheel1", "allowed", "verdict"} <= set(entry["readings"][0])
    assert len(entry["readings"]) == 48


def test_console_entry_point_runs_a_file():
    result = subprocess.run(
        [sys.executable, "-m", "wip_pin", "check", "--equations", str(EXAMPLES / "nxtway_gs.py"), "--states", "50",
         "--quiet"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )  # fmt: skip
    assert result.returncode == 1, result.stderr
    assert "3 hold, 2 fail" in result.stdout


def test_exact_linearization_agrees_with_the_engines_finite_differences(default_wip):
    """The first-order nu_dot of the check against the LQR's finite-difference (A, B) (a second computation)."""
    from wip_pin.engine.coordinates import V_PITCH
    from wip_pin.equations.linearization import LinearTruth, sample_perturbations
    from wip_pin.simulation.control import linearise_upright

    truth = LinearTruth(default_wip, sample_perturbations(64, 0))
    reference = linearise_upright(default_wip)
    sample = truth.sample
    state = np.column_stack([sample.dq[:, V_PITCH], sample.nu])  # (alpha, alpha_dot, v, theta_dot)
    expected = (state @ reference.A.T + sample.tau @ reference.B.T)[:, 1:]
    # central differences with step 1e-5: truncation ~1e-8 relative (LINEARISATION_STEP's comment)
    assert np.abs(truth.nu_dot("random") - expected).max() < 1e-6 * np.abs(expected).max()


HESSIAN_FILE = """
from wip_pin.equations import *
from wip_pin.equations import diff, mass_matrix

I_theta = 2 * I_Wzz + I_Bzz * cos(alpha) ** 2 + m_W * d**2 / 2 + (I_Bxx + m_b * b**2) * sin(alpha) ** 2
m = m_b + 2 * m_W
L = (
    m * x_dot**2 / 2 + m * y_dot**2 / 2 + I_theta * theta_dot**2 / 2 + (m_b * b**2 + I_Byy) * alpha_dot**2 / 2
    + I_Wyy * (phi1_dot**2 + phi2_dot**2) / 2
    - m_b * b * sin(alpha) * sin(theta) * x_dot * theta_dot + m_b * b * cos(alpha) * cos(theta) * alpha_dot * x_dot
    + m_b * b * sin(alpha) * cos(theta) * theta_dot * y_dot + m_b * b * cos(alpha) * sin(theta) * alpha_dot * y_dot
    - m_b * g * b * cos(alpha)
)
rates = [x_dot, y_dot, theta_dot, alpha_dot, phi1_dot, phi2_dot]
mass_matrix([[diff(diff(L, a), c) for c in rates] for a in rates], speeds=rates, name="hessian")
mass_matrix([[2 * diff(diff(L, a), c) for c in rates] for a in rates], speeds=rates, name="doubled")
"""


def test_mass_matrix_on_TQ_from_the_lagrangians_hessian(tmp_path):
    """The six-speed mass matrix declared as the Hessian (by diff) of the corrected Lagrangian holds."""
    path = tmp_path / "hessian.py"
    path.write_text(HESSIAN_FILE)
    report = check(path, states=100)
    hessian = report.result("hessian")
    assert hessian.verdict == "holds", hessian.error
    assert {r.wheel_angles for r in hessian.holds_under} == {"absolute"}
    doubled = report.result("doubled")
    assert doubled.verdict == "fails" and "off by a factor 1/2" in doubled.diagnosis


REPORT_ROW = re.compile(
    r"^\| \[`(?P<id>[^`]+)`\]\(#[^)]*\) \| (?P<line>\d+) \| (?P<verdict>[^|]+) \| [^|]+ \| (?P<holds>[^|]+) \| "
    r"(?P<diagnosis>.*) \|$"
)


def report_rows(markdown):
    """id -> (line, verdict, holds under, diagnosis) of the summary table (residual digits left out)."""
    return {
        m["id"]: (m["line"], m["verdict"].strip(), m["holds"].strip(), m["diagnosis"].strip())
        for m in map(REPORT_ROW.match, markdown.splitlines())
        if m
    }


@pytest.mark.parametrize("name", ["paper_case2", "nxtway_gs", "broken"])
def test_committed_reports_are_current(name, monkeypatch, tmp_path, capsys):
    """Fails when docs/equations/NAME.md is stale: regenerate with
    `wip-pin check --equations examples/equations/NAME.py --markdown docs/equations/NAME.md` (from the root),
    the command this test runs."""
    from wip_pin.cli import main

    monkeypatch.chdir(ROOT)
    committed = (ROOT / "docs" / "equations" / f"{name}.md").read_text()
    out = tmp_path / f"{name}.md"
    code = main(["check", "--equations", f"examples/equations/{name}.py", "--markdown", str(out)])
    capsys.readouterr()
    assert code in (0, 1)  # 1: a statement fails (the NXTway-GS yaw equation, the broken file)
    current = out.read_text()
    assert report_rows(committed) == report_rows(current) and len(report_rows(current)) >= 3
    strip = re.compile(r"\d\.\de[+-]\d\d")  # residual digits may differ by rounding between machines
    assert strip.sub("R", committed) == strip.sub("R", current)


def test_the_minimal_file_of_the_docs_runs(tmp_path):
    text = (ROOT / "docs" / "equations.md").read_text().split("## A minimal file")[1]
    path = tmp_path / "minimal.py"
    path.write_text(text.split("```python\n")[1].split("```")[0])
    report = check(path)
    assert [(r.id, r.verdict) for r in report.results] == [("rolling", "holds")]


READINGS_FILE = """
from wip_pin.equations import I_Wzz, define, dt, linearized, phi1, phi2, symbols, tau1, tau2
m, R, J_w, M, L, J_psi, J_phi, W, g = symbols(
    m="m_W", R="r", J_w="I_Wyy", M="m_b", L="b", J_psi="I_Byy", J_phi="I_Bzz", W="d", g="g"
)
phi = symbols(phi="theta")
psi = -symbols(psi="alpha")  # pitch positive backward
theta = define("theta", (phi1 + phi2) / 2 + psi)  # wheel angles relative to the body, made absolute
linearized(((2 * m + M) * R**2 + 2 * J_w) * dt(dt(theta)) + M * L * R * dt(dt(psi)), tau1 + tau2, name="backward")
yaw = 2 * m * W**2 + J_phi + 2 * J_w * W**2 / R**2 + 2 * I_Wzz  # W is half the track
linearized(yaw * dt(dt(phi)), W / R * (tau1 - tau2), name="half track, wheel 1 right")
"""


def test_pitch_sign_wheel_order_and_track_readings(tmp_path):
    path = tmp_path / "readings.py"
    path.write_text(READINGS_FILE)
    report = check(path)
    backward = report.result("backward")
    assert backward.verdict == "holds"
    assert {(r.pitch, r.wheel_angles) for r in backward.holds_under} == {("backward", "relative")}
    yaw = report.result("half track, wheel 1 right")
    assert yaw.verdict == "holds"
    assert {(r.track, r.wheel1) for r in yaw.holds_under} == {("half", "right")}


def test_reports_are_written_atomically(capsys, tmp_path, monkeypatch):
    import errno
    import os

    def no_space(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    old = b"old contents\n"
    targets = {option: tmp_path / f"report.{option}" for option in ("json", "markdown")}
    for path in targets.values():
        path.write_bytes(old)
    monkeypatch.setattr(os, "fsync", no_space)
    for option, path in targets.items():
        argv = ["check", "--equations", str(EXAMPLES / "nxtway_gs.py"), "--states", "20", f"--{option}", str(path)]
        code, _, err = run(capsys, *argv)
        assert code == 2 and "No space left" in err and path.read_bytes() == old
    assert sorted(os.listdir(tmp_path)) == sorted(p.name for p in targets.values())


PRINTED_FILE = """
from wip_pin.equations import *
from wip_pin.equations import accelerations, conventions, define, dt, identity

conventions(track="full", wheel_angles="absolute", torque="reaction")
h = define("h", (m_b + 2 * m_W) * r**2 + 2 * I_Wyy)
f = define("f", 2 * I_Wzz + I_Bzz * cos(alpha) ** 2 + m_W * d**2 / 2 + (I_Bxx + m_b * b**2) * sin(alpha) ** 2
           + d**2 / (2 * r**2) * I_Wyy)
u1 = define("u1", r * (tau1 + tau2) / 2)
identity(dt(p1), m_b * r * b * sin(alpha) * p2**2 / f**2 + u1, name="eqn:6")
u2 = define("u2", r * (tau2 - tau1) / d)
identity(dt(p2), -m_b * b * r * sin(alpha) * p2 * (p1 - r * m_b * b * cos(alpha) * alpha_dot) / (f * h) + u2,
         name="eqn:7")
identity(dt(p2), -m_b * b * r * sin(alpha) * p2 * (p1 + m_b * b * cos(alpha) * alpha_dot) / (f * h)
         + d * (tau2 - tau1) / (2 * r), name="momentum_dyn2")
identity(p2, (2 * I_Wzz + I_Bzz * cos(alpha) ** 2 + 2 * m_W * d**2 + (I_Bxx + m_b * b**2) * sin(alpha) ** 2
              + d**2 / (2 * r**2) * I_Wyy) * theta_dot, name="I_theta")
"""


def test_the_papers_printed_slips_are_found_one_by_one(tmp_path):
    """Each statement carries one of the paper's printed slips (docs/errata.md); the check finds each alone."""
    path = tmp_path / "printed.py"
    path.write_text(PRINTED_FILE)
    report = check(path)
    expected = {
        "eqn:6": "u1 is off by a factor 2/r",  # errata: u_1 = tau1 + tau2, not r (tau1 + tau2) / 2
        "eqn:7": "u2 is off by a factor d**2/(2*r**2)",  # errata: u_2 = d (tau2 - tau1) / (2 r)
        "momentum_dyn2": "is off by a factor -r",  # errata: [p1 - r m_b b cos(alpha) alpha_dot]
        "I_theta": "2*m_W*d**2*theta_dot is off by a factor 1/4",  # errata: m_W d^2 / 2
    }
    for name, text in expected.items():
        result = report.result(name)
        assert result.verdict == "fails" and text in result.diagnosis, (name, result.diagnosis)
        assert result.corrected is not None and result.corrected_max_rel_residual < 1e-9


def test_constraints_declared_together_are_checked_for_defining_D(tmp_path):
    path = tmp_path / "constraints.py"
    path.write_text(
        "from wip_pin.equations import constraints, cos, d, phi1_dot, phi2_dot, r, sin, theta, theta_dot, "
        "x_dot, y_dot\n"
        "rolling = x_dot * cos(theta) + y_dot * sin(theta) - r * (phi1_dot + phi2_dot) / 2\n"
        "lateral = -x_dot * sin(theta) + y_dot * cos(theta)\n"
        "yaw = theta_dot - r * (phi2_dot - phi1_dot) / d\n"
        "constraints(rolling, lateral, yaw, name='complete')\n"
        "constraints(rolling, yaw, 2 * rolling - yaw, name='incomplete')\n"
    )
    report = check(path)
    assert all(r.verdict == "holds" for r in report.results)
    assert "rank 3, they define D" in report.result("complete.1").notes
    assert "rank 2 of the 3" in report.result("incomplete.3").notes and "missing" in report.result("incomplete.3").notes


@pytest.mark.parametrize("robot", ["default", "segway"])
def test_examples_on_each_test_robot(robot):
    from helpers.robots import ROBOTS

    params = ROBOTS[robot]()
    case2 = run_equations_check(load_equation_file(str(EXAMPLES / "paper_case2.py")), params, states=STATES, seed=3)
    assert all(r.verdict == "holds" for r in case2.results)
    nxtway = run_equations_check(load_equation_file(str(EXAMPLES / "nxtway_gs.py")), params, states=STATES, seed=3)
    failing = {r.id for r in nxtway.results if r.verdict != "holds"}
    assert failing == {"phi equation", "state space (phi)"}
    assert nxtway.result("phi equation").diagnosis.startswith("a term is missing: 2*I_Wzz*phi_ddot")


def test_statements_declared_by_a_helper_or_a_loop_are_told_apart(tmp_path):
    path = tmp_path / "helper.py"
    path.write_text(
        "from wip_pin.equations import identity, r, v, phi1_dot, phi2_dot\n"
        "def rolling(scale):\n"
        "    identity(scale * v, scale * r * (phi1_dot + phi2_dot) / 2)\n"
        "rolling(1)\n"
        "for k in (1, 2):\n"
        "    identity(k * v, k * r * (phi1_dot + phi2_dot) / 2)\n"
        "identity(v, 2 * v, name='named')\n"
        "identity(v, v, name='named')\n"
    )
    report = check(path)
    assert [(r.id, r.line, r.verdict) for r in report.results] == [
        ("identity@4", 4, "holds"),
        ("identity@5", 5, "holds"),
        ("identity@5#2", 5, "holds"),
        ("named", 7, "fails"),
        ("error@8", 8, "error"),
    ]
    assert "exists already" in report.results[-1].error.message


def test_linearized_claims_are_first_order_and_need_their_value_at_upright(tmp_path):
    path = tmp_path / "first_order.py"
    path.write_text(
        "from wip_pin.equations import alpha, b, cos, g, linearized, m_b, sin\n"
        "linearized(m_b * g * b * cos(alpha), m_b * g * b, name='cos is 1')\n"
        "linearized(m_b * g * b * sin(alpha), m_b * g * b * alpha, name='sin is alpha')\n"
        "linearized(m_b * g * b * cos(alpha), 0, name='not zero at upright')\n"
        "linearized(m_b * g * b * sin(alpha), 2 * m_b * g * b * alpha, name='slope doubled')\n"
    )
    report = check(path)
    assert [r.verdict for r in report.results] == ["holds", "holds", "fails", "fails"]
    doubled = report.result("slope doubled").diagnosis  # either side's term, by 2 or 1/2, is one change
    assert "m_b*g*b*sin(alpha) is off by a factor 2" in doubled or "alpha is off by a factor 1/2" in doubled
    assert "does not hold at upright rest itself" in report.result("not zero at upright").diagnosis


def test_a_robot_the_symbols_cannot_describe_is_refused(capsys, tmp_path):
    text = wip_pin.build_urdf(wip_pin.WipParameters.default())
    body = '<origin xyz="0 0 0.2" rpy="0 0 0"/>\n      <mass value="1.5"/>'
    assert text.count(body) == 1
    urdf = tmp_path / "offset.urdf"
    urdf.write_text(text.replace(body, body.replace('xyz="0 0 0.2"', 'xyz="0.02 0 0.2"')))  # COM off the axis
    code, _, err = run(capsys, "check", "--equations", str(EXAMPLES / "nxtway_gs.py"), "--urdf", str(urdf))
    assert code == 2 and "WipParameters expresses" in err and len(err.strip().splitlines()) == 1


def test_a_urdf_of_an_expressible_robot_is_checked(capsys, tmp_path):
    urdf = tmp_path / "wip.urdf"
    urdf.write_text(wip_pin.build_urdf(wip_pin.WipParameters.default()))
    code, out, _ = run(capsys, "check", "--equations", str(EXAMPLES / "paper_case2.py"), "--urdf", str(urdf),
                       "--states", "100", "--quiet")  # fmt: skip
    assert code == 0 and "15 hold, 0 fail" in out


def test_too_many_states_for_an_equation_file_is_a_one_line_error(capsys):
    from wip_pin.cli import main
    from wip_pin.cli.check_equations import MAX_EQUATION_STATES

    code = main(["check", "--equations", str(ROOT / "examples/equations/paper_case2.py"), "--states", "1000000"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert "'--states'" in err[0] and str(MAX_EQUATION_STATES) in err[0]
