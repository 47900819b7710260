"""The wip-pin command line: outputs, exit codes, no tracebacks."""

import json
import subprocess
import sys

import pytest

import wip_pin
from wip_pin.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_params_prints_loadable_toml(capsys, tmp_path):
    code, out, _ = run(capsys, "params")
    assert code == 0
    path = tmp_path / "p.toml"
    path.write_text(out)
    assert wip_pin.load_parameters(path) == wip_pin.WipParameters.default()
    assert run(capsys, "params", "--out", str(tmp_path / "q.toml"))[0] == 0
    assert (tmp_path / "q.toml").read_text() == out


def test_params_from_urdf(capsys, tmp_path):
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(wip_pin.build_urdf(wip_pin.WipParameters.default()))
    code, out, _ = run(capsys, "params", "--urdf", str(urdf))
    assert code == 0 and "body_mass = 1.5" in out


def test_urdf_check_detects_stale_files(capsys, tmp_path):
    path = tmp_path / "wip.urdf"
    assert run(capsys, "urdf", "--out", str(path))[0] == 0
    assert run(capsys, "urdf", "--check", str(path))[0] == 0
    path.write_text(path.read_text().replace('value="1.5"', 'value="1.6"'))
    code, _, err = run(capsys, "urdf", "--check", str(path))
    assert code == 1 and "stale" in err
    code, _, err = run(capsys, "urdf", "--check", str(tmp_path / "missing.urdf"))
    assert code == 2 and "no such" in err


def test_urdf_with_other_parameters(capsys, tmp_path):
    params = tmp_path / "p.toml"
    wip_pin.save_parameters(wip_pin.WipParameters.default().with_values(body_mass=3.0), params)
    code, out, _ = run(capsys, "urdf", "--params", str(params))
    assert code == 0 and wip_pin.read_parameters(out).body_mass == 3.0


def test_dynamics_json_matches_the_api(capsys):
    code, out, _ = run(capsys, "dynamics", "--alpha", "0.2", "--forward-velocity", "0.5", "--tau-left", "0.1", "--json")
    assert code == 0
    result = json.loads(out)
    wip = wip_pin.load_wip(wip_pin.WipParameters.default())
    expected = wip.reduced_accelerations(0.2, 0.0, 0.5, 0.0, 0.1, 0.0)
    assert [result["alpha_ddot"], result["forward_acceleration"], result["yaw_acceleration"]] == pytest.approx(
        list(expected), rel=1e-14
    )


def test_dynamics_table(capsys):
    code, out, _ = run(capsys, "dynamics", "--alpha", "0.1")
    assert code == 0 and "alpha_ddot" in out and "p1" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["dynamics", "--alpha", "nan"], "'alpha' = nan"),
        (["dynamics", "--yaw-rate", "inf"], "'yaw_rate' = inf"),
        (["dynamics", "--alpha", "inf"], "'alpha' = inf"),
        (["dynamics", "--params", "/nonexistent.toml"], "no such parameter file"),
        (["dynamics", "--urdf", "/nonexistent.urdf"], "no such URDF file"),
        (["urdf", "--out", "/nonexistent-dir/x.urdf"], "does not exist"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_output_never_overwrites_an_input(capsys, tmp_path):
    params = tmp_path / "p.toml"
    wip_pin.save_parameters(wip_pin.WipParameters.default(), params)
    before = params.read_bytes()
    code, _, err = run(capsys, "urdf", "--params", str(params), "--out", str(params))
    assert code == 2 and "is an input" in err
    assert params.read_bytes() == before


def test_argparse_errors_exit_2(capsys):
    with pytest.raises(SystemExit) as info:
        main(["dynamics", "--alpha", "abc"])
    assert info.value.code == 2


def test_every_subcommand_has_help(capsys):
    """``wip-pin COMMAND --help`` for every subcommand, in this process."""
    from wip_pin.cli import get_argument_parser

    commands = get_argument_parser()._subparsers._group_actions[0].choices
    assert len(commands) == 9
    for command in commands:
        with pytest.raises(SystemExit) as info:
            main([command, "--help"])
        assert info.value.code == 0
        out, _ = capsys.readouterr()
        assert out.startswith(f"usage: wip-pin {command}")


#: Packages that ``import wip_pin`` and ``wip-pin --help`` must not load:
#: each costs up to seconds and is imported where it is used.
HEAVY_PACKAGES = ("yourdfpy", "trimesh", "matplotlib", "meshcat", "scipy")


def test_the_entry_point_and_its_help_load_no_heavy_package():
    """One real interpreter: ``python -m wip_pin --help`` works, and neither it nor ``import wip_pin`` loads them."""
    probe = (
        "import runpy, sys\n"
        "import wip_pin\n"
        f"after_import = [m for m in {HEAVY_PACKAGES!r} if m in sys.modules]\n"
        "sys.argv = ['wip-pin', '--help']\n"
        "try:\n"
        "    runpy.run_module('wip_pin', run_name='__main__')\n"
        "except SystemExit as exc:\n"
        "    assert exc.code == 0, exc.code\n"
        f"print(after_import, [m for m in {HEAVY_PACKAGES!r} if m in sys.modules])\n"
    )
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "usage: wip-pin" in result.stdout
    assert result.stdout.splitlines()[-1] == "[] []"
