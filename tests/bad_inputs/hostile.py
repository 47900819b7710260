"""Hostile inputs and outputs: devices, FIFOs, links, bombs, huge numbers, parser disagreements.

Each case builds what it needs inside a temporary directory (``DIR/`` in
its command line): device nodes with ``mknod`` (the tests run as root),
FIFOs, sockets, symbolic links, oversized or malicious files. Nothing is
created outside that directory. Every case runs as a real ``wip-pin``
process under an address-space limit of :data:`MEMORY_LIMIT_KIB` (the
``ulimit -v`` of the README's "Limits on inputs"), with standard input
closed, and must exit with ``code`` and one line on standard error holding
every fragment; afterwards each path in ``untouched`` must be what it was
(the same node type, the same bytes for regular files).

Used by ``tests/test_hostile_inputs.py``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from bad_inputs.hostile_files import (
    default_parameters,
    make_all,
    make_billion_laughs,
    make_deep_nesting,
    make_device,
    make_eccentric_wheel,
    make_entity_mass,
    make_external_entity,
    make_fifo,
    make_header_lies,
    make_huge_comment,
    make_huge_value,
    make_inertia_1e308,
    make_joint_name,
    make_latin1_declared,
    make_local_file_urdf,
    make_many_members,
    make_mimic,
    make_missing_ixy,
    make_package_mesh,
    make_pickled,
    make_radius_1e300,
    make_revolute_locked,
    make_socket,
    make_sparse,
    make_symlink,
    make_trajectory,
    make_two_parents,
    make_urdf,
    make_write,
    make_zip_bomb,
    robot_text,
)

import wip_pin
from wip_pin.simulation.simulate import DEFAULT_DT, InitialState, SimulationOptions
from wip_pin.simulation.trajectory import save_trajectory

#: Address-space limit of every hostile case [KiB] (``ulimit -v``): a check
#: of 100 000 states runs within it (618 MB resident measured), so a case that
#: reads or decompresses without bound fails it with a MemoryError.
MEMORY_LIMIT_KIB = 1_000_000


@dataclass(frozen=True)
class HostileCase:
    """One hostile input or output and what ``wip-pin`` must do with it.

    Attributes:
        id: Case name.
        argv: Command line; ``DIR/`` is replaced by the case's directory.
        fragments: Texts the one-line error must contain.
        prepare: Builds the case's files in the directory.
        untouched: ``DIR/`` paths that must be unchanged afterwards.
        stdout: ``pipe`` (default), ``closed``, or a ``DIR/`` path opened for writing as standard output.
        code: Expected exit code.
    """

    id: str
    argv: tuple[str, ...]
    fragments: tuple[str, ...]
    prepare: Callable[[Path], None]
    untouched: tuple[str, ...] = ()
    stdout: str = "pipe"
    code: int = 2


# -- parameter files -----------------------------------------------------------------------------------------------

_PARAMS = wip_pin.WipParameters.default().to_toml()


def _params_with(key: str, value: str) -> str:
    lines = [line for line in _PARAMS.splitlines() if not line.startswith(f"{key} =")]
    return "\n".join([*lines, f"{key} = {value}"]) + "\n"


SIM_OUT = ("--out", "DIR/run.npz", "--plot", "DIR/run.png", "--html", "DIR/run.html")
CHECK_OUT = ("--json", "DIR/report.json", "--markdown", "DIR/errata.md")

HOSTILE_CASES: list[HostileCase] = [
    # -- outputs that are not regular files ------------------------------------------------------------------------
    HostileCase(
        "out_character_device",
        ("params", "--out", "DIR/fake_null"),
        ("fake_null", "is a character device, not a regular file"),
        make_device("fake_null", 1, 3),
        ("DIR/fake_null",),
    ),
    HostileCase(
        "out_fifo",
        ("params", "--out", "DIR/fake_fifo"),
        ("fake_fifo", "is a FIFO (named pipe), not a regular file"),
        make_fifo("fake_fifo"),
        ("DIR/fake_fifo",),
    ),
    HostileCase(
        "out_symlink_to_stdout",
        ("params", "--out", "DIR/fake_stdout"),
        ("fake_stdout", "through /proc"),
        make_symlink("fake_stdout", "/proc/self/fd/1"),
        ("DIR/fake_stdout",),
    ),
    HostileCase(
        "out_symlink_to_stdout_redirected_to_a_file",
        ("params", "--out", "DIR/fake_stdout"),
        ("fake_stdout", "through /proc"),
        make_all(make_symlink("fake_stdout", "/proc/self/fd/1"), make_write("captured.txt", b"shell output\n")),
        ("DIR/fake_stdout", "DIR/captured.txt"),
        stdout="DIR/captured.txt",
    ),
    HostileCase(
        "out_dev_fd_path",
        ("urdf", "--out", "/dev/fd/1"),
        ("/dev/fd/1", "through /proc"),
        make_write("captured.txt", b"shell output\n"),
        ("DIR/captured.txt",),
        stdout="DIR/captured.txt",
    ),
    HostileCase(
        "json_symlink_to_device",
        ("check", "--states", "3", "--json", "DIR/report.json"),
        ("report.json", "is a character device"),
        make_symlink("report.json", "DIR/fake_null", make_device("fake_null", 1, 3)),
        ("DIR/report.json", "DIR/fake_null"),
    ),
    HostileCase(
        "markdown_full_device",
        ("check", "--states", "3", "--markdown", "DIR/fake_full"),
        ("fake_full", "is a character device"),
        make_device("fake_full", 1, 7),
        ("DIR/fake_full",),
    ),
    HostileCase(
        "out_dangling_symlink",
        ("urdf", "--out", "DIR/dangling.urdf"),
        ("dangling.urdf", "symbolic link to a file that does not exist"),
        make_symlink("dangling.urdf", "DIR/nowhere/robot.urdf"),
        ("DIR/dangling.urdf",),
    ),
    HostileCase(
        "out_socket",
        ("params", "--out", "DIR/sock"),
        ("sock", "is a socket"),
        make_socket("sock"),
        ("DIR/sock",),
    ),
    HostileCase(
        "out_name_too_long",
        ("params", "--out", "DIR/" + "n" * 300 + ".toml"),
        ("file name longer than 255 bytes",),
        lambda directory: None,
    ),
    HostileCase(
        "simulate_html_to_fifo",
        ("simulate", "--duration", "0.1", "--html", "DIR/fifo.html", "--out", "DIR/run.npz"),
        ("fifo.html", "FIFO"),
        make_all(make_fifo("fifo.html"), make_write("run.npz", b"previous run\n")),
        ("DIR/fifo.html", "DIR/run.npz"),
    ),
    HostileCase(
        "simulate_out_and_plot_to_stdout",
        ("simulate", "--duration", "0.1", "--out", "-", "--plot", "-"),
        ("--out writes a file and cannot write to standard output",),
        lambda directory: None,
    ),
    HostileCase(
        "simulate_plot_unknown_extension",
        ("simulate", "--duration", "0.1", "--plot", "DIR/run.bmp", "--out", "DIR/run.npz"),
        ("run.bmp", "extension '.bmp' is not a figure format", ".png, .jpg, .jpeg, .pdf, .svg"),
        make_write("run.npz", b"previous run\n"),
        ("DIR/run.npz",),
    ),
    HostileCase(
        "simulate_out_unknown_extension",
        ("simulate", "--duration", "0.1", "--out", "DIR/run.txt"),
        ("run.txt", "extension '.txt' is not a trajectory format", ".npz", ".csv"),
        lambda directory: None,
    ),
    HostileCase(
        "stdout_full_device",
        ("params",),
        ("cannot write to standard output", "No space left on device"),
        make_device("fake_full", 1, 7),
        ("DIR/fake_full",),
        stdout="DIR/fake_full",
    ),
    HostileCase(
        "stdout_closed",
        ("params",),
        ("standard output is closed",),
        lambda directory: None,
        stdout="closed",
    ),
    # -- inputs that are not regular files, or too large -----------------------------------------------------------
    HostileCase(
        "urdf_dev_zero",
        ("params", "--urdf", "DIR/zero"),
        ("zero", "is a character device, expected a URDF file"),
        make_device("zero", 1, 5),
        ("DIR/zero",),
    ),
    HostileCase(
        "urdf_fifo",
        ("check", "--states", "3", "--urdf", "DIR/robot.urdf"),
        ("robot.urdf", "is a FIFO (named pipe), expected a URDF file"),
        make_fifo("robot.urdf"),
        ("DIR/robot.urdf",),
    ),
    HostileCase(
        "params_dev_zero",
        ("simulate", "--params", "DIR/zero", *SIM_OUT),
        ("zero", "is a character device, expected a TOML parameter file"),
        make_device("zero", 1, 5),
        ("DIR/zero",),
    ),
    HostileCase(
        "trajectory_dev_zero",
        ("replay", "DIR/zero", "--html", "DIR/replay.html"),
        ("zero", "is a character device, expected a trajectory file"),
        make_device("zero", 1, 5),
        ("DIR/zero",),
    ),
    HostileCase(
        "trajectory_fifo",
        ("replay", "DIR/run.npz", "--html", "DIR/replay.html"),
        ("run.npz", "FIFO"),
        make_fifo("run.npz"),
        ("DIR/run.npz",),
    ),
    HostileCase(
        "urdf_too_large",
        ("dynamics", "--urdf", "DIR/big.urdf"),
        ("big.urdf", "is 17825792 bytes, larger than the 16777216 bytes accepted for a URDF file"),
        make_sparse("big.urdf", 17 * 1024 * 1024),
        ("DIR/big.urdf",),
    ),
    HostileCase(
        "params_too_large",
        ("params", "--params", "DIR/big.toml"),
        ("big.toml", "larger than the 1048576 bytes accepted"),
        make_sparse("big.toml", 2 * 1024 * 1024),
        ("DIR/big.toml",),
    ),
    # -- URDFs the two parsers could read differently --------------------------------------------------------------
    HostileCase(
        "urdf_huge_comment_before_a_link",
        ("params", "--urdf", "DIR/comment.urdf"),
        ("comment.urdf", "malformed XML", "Comment too big"),
        make_urdf("comment.urdf", make_huge_comment),
        ("DIR/comment.urdf",),
    ),
    HostileCase(
        "urdf_nesting_too_deep",
        ("simulate", "--urdf", "DIR/deep.urdf", *SIM_OUT),
        ("deep.urdf", "malformed XML", "Excessive depth"),
        make_urdf("deep.urdf", make_deep_nesting),
        ("DIR/deep.urdf",),
    ),
    HostileCase(
        "urdf_entity_as_mass",
        ("params", "--urdf", "DIR/entity.urdf"),
        ("entity.urdf", "DOCTYPE or entity declaration: refused"),
        make_urdf("entity.urdf", make_entity_mass),
        ("DIR/entity.urdf",),
    ),
    HostileCase(
        "urdf_billion_laughs",
        ("check", "--states", "3", "--urdf", "DIR/laughs.urdf"),
        ("laughs.urdf", "DOCTYPE or entity declaration: refused"),
        make_urdf("laughs.urdf", make_billion_laughs),
        ("DIR/laughs.urdf",),
    ),
    HostileCase(
        "urdf_external_entity",
        ("dynamics", "--urdf", "DIR/xxe.urdf"),
        ("xxe.urdf", "DOCTYPE or entity declaration: refused"),
        make_urdf("xxe.urdf", make_external_entity),
        ("DIR/xxe.urdf",),
    ),
    HostileCase(
        "urdf_tab_in_joint_name",
        ("dynamics", "--urdf", "DIR/tab.urdf"),
        ("tab.urdf", "joint name", "whitespace or control characters"),
        make_urdf("tab.urdf", make_joint_name("left&#9;wheel")),
        ("DIR/tab.urdf",),
    ),
    HostileCase(
        "urdf_newline_in_joint_name",
        ("check", "--states", "3", "--urdf", "DIR/newline.urdf"),
        ("newline.urdf", "joint name", "whitespace or control characters"),
        make_urdf("newline.urdf", make_joint_name("left&#10;wheel")),
        ("DIR/newline.urdf",),
    ),
    HostileCase(
        "urdf_misdeclared_encoding",
        ("params", "--urdf", "DIR/latin1.urdf"),
        ("latin1.urdf", "declares encoding 'ISO-8859-1'", "expected UTF-8"),
        make_urdf("latin1.urdf", make_latin1_declared),
        ("DIR/latin1.urdf",),
    ),
    HostileCase(
        "urdf_utf16",
        ("params", "--urdf", "DIR/utf16.urdf"),
        ("utf16.urdf", "cannot read as UTF-8 text"),
        make_write("utf16.urdf", robot_text().encode("utf-16")),
        ("DIR/utf16.urdf",),
    ),
    HostileCase(
        "urdf_link_with_two_parents",
        ("params", "--urdf", "DIR/parents.urdf"),
        ("parents.urdf", "link 'left_wheel' has two parents"),
        make_urdf("parents.urdf", make_two_parents),
        ("DIR/parents.urdf",),
    ),
    HostileCase(
        "urdf_inertia_missing_ixy",
        ("params", "--urdf", "DIR/ixy.urdf"),
        ("ixy.urdf", "link 'body'", "has no ixy", "all six values"),
        make_urdf("ixy.urdf", make_missing_ixy),
        ("DIR/ixy.urdf",),
    ),
    HostileCase(
        "urdf_mimic",
        ("simulate", "--urdf", "DIR/mimic.urdf", *SIM_OUT),
        ("mimic.urdf", "'right_wheel_joint' has <mimic>"),
        make_urdf("mimic.urdf", make_mimic),
        ("DIR/mimic.urdf",),
    ),
    HostileCase(
        "urdf_revolute_wheel_locked",
        ("params", "--urdf", "DIR/locked.urdf"),
        ("locked.urdf", "'left_wheel_joint' has limits [0.0, 0.0]", "make it 'continuous'"),
        make_urdf("locked.urdf", make_revolute_locked),
        ("DIR/locked.urdf",),
    ),
    HostileCase(
        "urdf_eccentric_wheel",
        ("params", "--urdf", "DIR/eccentric.urdf"),
        ("eccentric.urdf", "an eccentric wheel"),
        make_urdf("eccentric.urdf", make_eccentric_wheel),
        ("DIR/eccentric.urdf",),
    ),
    HostileCase(
        "urdf_inertia_1e308",
        ("params", "--urdf", "DIR/inertia.urdf"),
        ("inertia.urdf", "link 'body' has an inertia of 1e+308", "at most 1e+12"),
        make_urdf("inertia.urdf", make_inertia_1e308),
        ("DIR/inertia.urdf",),
    ),
    HostileCase(
        "urdf_radius_1e300",
        ("dynamics", "--urdf", "DIR/radius.urdf"),
        ("radius.urdf", "cylinder radius 1e+300", "<= 1e+12 m"),
        make_urdf("radius.urdf", make_radius_1e300),
        ("DIR/radius.urdf",),
    ),
    HostileCase(
        "params_urdf_package_mesh",
        ("params", "--urdf", "DIR/package.urdf"),
        ("package.urdf", "package://wip_description/meshes/body.stl", "--package-dir DIR"),
        make_urdf("package.urdf", make_package_mesh),
        ("DIR/package.urdf",),
    ),
    # -- trajectory files --------------------------------------------------------------------------------------------
    HostileCase(
        "trajectory_urdf_entry_names_a_device",
        ("replay", "DIR/run.npz", "--html", "DIR/replay.html"),
        ("run.npz", "entry 'urdf' holds no URDF text", "never a file name"),
        make_trajectory("run.npz", urdf=np.array("/dev/zero")),
        ("DIR/run.npz",),
    ),
    HostileCase(
        "trajectory_urdf_entry_names_a_local_file",
        ("replay", "DIR/run.npz", "--html", "DIR/replay.html"),
        ("run.npz", "entry 'urdf' holds no URDF text"),
        make_local_file_urdf("run.npz"),
        ("DIR/run.npz", "DIR/other.urdf"),
    ),
    HostileCase(
        "trajectory_urdf_entry_too_large",
        ("replay", "DIR/big_robot.npz", "--html", "DIR/replay.html"),
        ("big_robot.npz", "larger than the 16777216 bytes accepted for a URDF"),
        make_trajectory(
            "big_robot.npz",
            urdf=lambda: np.array(robot_text().replace("</robot>", "<!--" + "\u00e9" * 9_000_000 + "--></robot>")),
        ),
        ("DIR/big_robot.npz",),
    ),
    HostileCase(
        "trajectory_zip_bomb",
        ("replay", "DIR/bomb.npz", "--html", "DIR/replay.html"),
        ("bomb.npz", "entry 'energy' decompresses to", "at most"),
        make_zip_bomb("bomb.npz"),
        ("DIR/bomb.npz",),
    ),
    HostileCase(
        "trajectory_header_claims_more_than_it_holds",
        ("replay", "DIR/lies.npz", "--html", "DIR/replay.html"),
        ("lies.npz", "entry 'time' declares shape (1099511627776,)"),
        make_header_lies("lies.npz"),
        ("DIR/lies.npz",),
    ),
    HostileCase(
        "trajectory_thousands_of_members",
        ("replay", "DIR/many.npz", "--html", "DIR/replay.html"),
        ("many.npz", "holds 5000 members", "at most 64"),
        make_many_members("many.npz"),
        ("DIR/many.npz",),
    ),
    HostileCase(
        "trajectory_pickled_entry",
        ("replay", "DIR/pickle.npz", "--html", "DIR/replay.html"),
        ("pickle.npz", "entry 'metadata_json' holds object values"),
        make_pickled("pickle.npz"),
        ("DIR/pickle.npz",),
    ),
    HostileCase(
        "trajectory_time_1e308",
        ("replay", "DIR/time.npz", "--html", "DIR/replay.html"),
        ("time.npz", "'time' holds 1e+308", "below 1e+15"),
        make_trajectory("time.npz", time=make_huge_value("time", 1e308)),
        ("DIR/time.npz",),
    ),
    HostileCase(
        "trajectory_q_minus_1e308",
        ("replay", "DIR/q.npz", "--html", "DIR/replay.html"),
        ("q.npz", "'q' holds 1e+308"),
        make_trajectory("q.npz", q=make_huge_value("q", -1e308)),
        ("DIR/q.npz",),
    ),
    HostileCase(
        "trajectory_metadata_nested_deep",
        ("replay", "DIR/meta.npz", "--html", "DIR/replay.html"),
        ("meta.npz", "nested too deeply"),
        make_trajectory("meta.npz", metadata_json=np.array("[" * 100_000 + "]" * 100_000)),
        ("DIR/meta.npz",),
    ),
    # -- numbers that are finite but overflow ------------------------------------------------------------------------
    HostileCase(
        "params_400_digit_integer",
        ("params", "--params", "DIR/digits.toml"),
        ("digits.toml", "'body_mass'", "overflows double precision"),
        make_write("digits.toml", _params_with("body_mass", "9" * 400)),
        ("DIR/digits.toml",),
    ),
    HostileCase(
        "params_array_nested_deep",
        ("params", "--params", "DIR/deep.toml"),
        ("deep.toml", "nested too deeply"),
        make_write("deep.toml", _params_with("body_inertia", "[" * 100_000 + "]" * 100_000)),
        ("DIR/deep.toml",),
    ),
    HostileCase(
        "params_key_with_escape_sequence",
        ("params", "--params", "DIR/escape.toml"),
        ("escape.toml", "\\x1b[31mred", "one of the fields body_mass"),
        make_write("escape.toml", _PARAMS + '"\\u001b[31mred" = 1.0\n'),
        ("DIR/escape.toml",),
    ),
    HostileCase(
        "params_key_with_newline",
        ("params", "--params", "DIR/newline.toml"),
        ("newline.toml", "two\\nlines"),
        make_write("newline.toml", _PARAMS + '"two\\nlines" = 1.0\n'),
        ("DIR/newline.toml",),
    ),
    HostileCase(
        "params_inertia_1e308",
        ("check", "--states", "3", "--params", "DIR/inertia.toml"),
        ("inertia.toml", "'body_inertia'", "<= 1e+12"),
        make_write("inertia.toml", _params_with("body_inertia", "[1e308, 1e308, 1e308]")),
        ("DIR/inertia.toml",),
    ),
    HostileCase(
        "params_gravity_1e308",
        ("dynamics", "--params", "DIR/gravity.toml"),
        ("gravity.toml", "'gravity' = 1e+308", "<= 1e+12"),
        make_write("gravity.toml", _params_with("gravity", "1e308")),
        ("DIR/gravity.toml",),
    ),
    HostileCase(
        "params_radius_1e300",
        ("dynamics", "--params", "DIR/radius.toml"),
        ("radius.toml", "'wheel_radius' = 1e+300", "<= 1e+12"),
        make_write("radius.toml", _params_with("wheel_radius", "1e300")),
        ("DIR/radius.toml",),
    ),
    # -- options -----------------------------------------------------------------------------------------------------
    HostileCase(
        "check_states_past_the_maximum",
        ("check", "--states", "1000000000000", *CHECK_OUT),
        ("'states' = 1000000000000", "at most 10000000"),
        lambda directory: None,
    ),
    HostileCase(
        "check_states_1e8",
        ("check", "--states", "100000000", *CHECK_OUT),
        ("'states' = 100000000", "at most 10000000"),
        lambda directory: None,
    ),
    HostileCase(
        "check_jobs_zero",
        ("check", "--jobs", "0", *CHECK_OUT),
        ("'jobs' = 0", "from 1 to 256"),
        lambda directory: None,
    ),
    HostileCase(
        "check_jobs_1e9",
        ("check", "--jobs", "1000000000", *CHECK_OUT),
        ("'jobs' = 1000000000", "from 1 to 256"),
        lambda directory: None,
    ),
    HostileCase(
        "simulate_torque_limit_1e308",
        ("simulate", "--torque-limit", "1e308", *SIM_OUT),
        ("'--torque-limit' = 1e+308", "at most"),
        lambda directory: None,
    ),
    HostileCase(
        "simulate_step_the_integrator_cannot_resolve",
        ("simulate", "--duration", "1e9", "--dt", "1000", *SIM_OUT),
        ("'--dt' = 1000.0", "pendulum time"),
        lambda directory: None,
    ),
    HostileCase(
        "simulate_duration_needs_too_many_steps",
        ("simulate", "--duration", "1e9", *SIM_OUT),
        ("'--duration' = 1000000000.0", "at most 1000000 steps", f"--dt {DEFAULT_DT:g} s"),
        lambda directory: None,
    ),
    HostileCase(
        "simulate_alpha0_through_the_ground",
        ("simulate", "--alpha0", "2", *SIM_OUT),
        ("'--alpha0' = 2.0", "where the body clears the ground"),
        lambda directory: None,
    ),
]


def make_reference_trajectory(path: Path) -> None:
    """A real short run saved to ``path`` (for the tests' own positive cases)."""
    wip = wip_pin.load_wip(default_parameters())
    save_trajectory(wip_pin.simulate(wip, InitialState(alpha=0.1), SimulationOptions(0.05, dt=0.01)), path)
