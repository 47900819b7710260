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

import os
import socket
import stat
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import wip_pin
from wip_pin.simulation.simulate import DEFAULT_DT, InitialState, SimulationOptions
from wip_pin.simulation.trajectory import save_trajectory

#: Address-space limit of every hostile case [KiB] (``ulimit -v``): a check
#: of 100 000 states runs within it (618 MB resident measured), so a case that
#: reads or decompresses without bound fails it with a MemoryError.
MEMORY_LIMIT_KIB = 1_000_000

#: Size the zip bomb's member decompresses to [bytes]: past the 512 MiB a
#: trajectory may hold, and not far below the memory limit.
BOMB_BYTES = 768 * 1024 * 1024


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


def robot_text(**changes: float) -> str:
    """The default robot's URDF text."""
    return wip_pin.build_urdf(wip_pin.WipParameters.default().with_values(**changes) if changes else _default())


def _default() -> wip_pin.WipParameters:
    return wip_pin.WipParameters.default()


def _replace_once(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def _write(name: str, content: str | bytes) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        data = content.encode("utf-8") if isinstance(content, str) else content
        (directory / name).write_bytes(data)

    return prepare


def _urdf(name: str, edit: Callable[[str], str]) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        (directory / name).write_text(edit(robot_text()))

    return prepare


def _device(name: str, major: int, minor: int) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        os.mknod(directory / name, 0o666 | stat.S_IFCHR, os.makedev(major, minor))

    return prepare


def _fifo(name: str) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        os.mkfifo(directory / name)

    return prepare


def _symlink(name: str, target: str, then: Callable[[Path], None] | None = None) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        if then is not None:
            then(directory)
        os.symlink(target.replace("DIR/", f"{directory}/"), directory / name)

    return prepare


def _socket(name: str) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        server.bind(str(directory / name))
        server.close()  # the socket node stays

    return prepare


def _sparse(name: str, size: int) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        with open(directory / name, "wb") as stream:
            stream.truncate(size)

    return prepare


def _both(*steps: Callable[[Path], None]) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        for step in steps:
            step(directory)

    return prepare


# -- trajectory files ----------------------------------------------------------------------------------------------


def _run_contents() -> dict[str, np.ndarray]:
    """The entries of a real short run's trajectory file."""
    import io

    wip = wip_pin.load_wip(_default())
    trajectory = wip_pin.simulate(wip, InitialState(alpha=0.1), SimulationOptions(0.05, dt=0.01))
    buffer = io.BytesIO()
    from wip_pin.simulation.trajectory import write_trajectory

    write_trajectory(trajectory, buffer)
    buffer.seek(0)
    with np.load(buffer, allow_pickle=False) as npz:
        return {key: npz[key] for key in npz.files}


def _trajectory(name: str, **changes) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        contents = {**_run_contents(), **changes}
        np.savez_compressed(directory / name, **{k: v() if callable(v) else v for k, v in contents.items()})

    return prepare


def _zip_bomb(name: str) -> Callable[[Path], None]:
    """A real run with one entry replaced by 768 MiB of zeros, deflated to under 1 MB."""

    def prepare(directory: Path) -> None:
        contents = _run_contents()
        path = directory / name
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
            for key, value in contents.items():
                if key == "energy":
                    continue
                with archive.open(f"{key}.npy", "w") as member:
                    np.lib.format.write_array(member, value)
            header = {"descr": "<f8", "fortran_order": False, "shape": (BOMB_BYTES // 8,)}
            with archive.open("energy.npy", "w", force_zip64=True) as member:
                np.lib.format.write_array_header_1_0(member, header)
                block = bytes(1 << 24)
                for _ in range(BOMB_BYTES // len(block)):
                    member.write(block)

    return prepare


def _header_lies(name: str) -> Callable[[Path], None]:
    """An entry whose .npy header claims 2^40 numbers in a member of a few bytes."""

    def prepare(directory: Path) -> None:
        contents = _run_contents()
        with zipfile.ZipFile(directory / name, "w", zipfile.ZIP_DEFLATED) as archive:
            for key, value in contents.items():
                with archive.open(f"{key}.npy", "w") as member:
                    if key == "time":
                        header = {"descr": "<f8", "fortran_order": False, "shape": (2**40,)}
                        np.lib.format.write_array_header_1_0(member, header)
                        member.write(np.zeros(3).tobytes())
                    else:
                        np.lib.format.write_array(member, value)

    return prepare


def _many_members(name: str) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        with zipfile.ZipFile(directory / name, "w") as archive:
            for i in range(5000):
                archive.writestr(f"x{i}.npy", b"")

    return prepare


def _pickled(name: str) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        contents = _run_contents()
        with zipfile.ZipFile(directory / name, "w") as archive:
            for key, value in contents.items():
                with archive.open(f"{key}.npy", "w") as member:
                    if key == "metadata_json":
                        np.lib.format.write_array(member, np.array([{"a": 1}], dtype=object), allow_pickle=True)
                    else:
                        np.lib.format.write_array(member, value)

    return prepare


def _huge_value(key: str, value: float):
    def change():
        contents = _run_contents()
        array = contents[key].copy()
        array.flat[len(array) // 2] = value
        if key == "time":
            array[-1] = value  # still increasing
        return array

    return change


def _local_file_urdf(name: str) -> Callable[[Path], None]:
    """A trajectory whose 'urdf' entry names a local URDF file instead of holding its text."""

    def prepare(directory: Path) -> None:
        (directory / "other.urdf").write_text(robot_text())
        _trajectory(name, urdf=np.array(str(directory / "other.urdf")))(directory)

    return prepare


# -- URDF edits ----------------------------------------------------------------------------------------------------

_FIXED_3KG_LINK = """
  <link name="battery">
    <inertial><origin xyz="0 0 0.1"/><mass value="3.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="battery_mount" type="fixed"><parent link="body"/><child link="battery"/></joint>
</robot>"""


def _huge_comment(text: str) -> str:
    return _replace_once(text, "</robot>", "<!-- " + "x" * (11 * 1024 * 1024) + " -->" + _FIXED_3KG_LINK)


def _deep_nesting(text: str) -> str:
    return _replace_once(text, "</robot>", "<a>" * 300 + "</a>" * 300 + _FIXED_3KG_LINK)


def _entity_mass(text: str) -> str:
    text = _replace_once(text, '<?xml version="1.0"?>', '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY m "1.5">]>')
    return _replace_once(text, '<mass value="1.5"/>', '<mass value="&m;"/>')


def _billion_laughs(text: str) -> str:
    entities = '<!ENTITY l0 "lol">' + "".join(f'<!ENTITY l{i} "{f"&l{i - 1};" * 10}">' for i in range(1, 10))
    text = _replace_once(text, '<?xml version="1.0"?>', f'<?xml version="1.0"?>\n<!DOCTYPE robot [{entities}]>')
    return _replace_once(text, '<robot name="wip">', '<robot name="wip"><!-- &l9; -->')


def _external_entity(text: str) -> str:
    doctype = '<!DOCTYPE robot [<!ENTITY secret SYSTEM "file:///etc/hostname">]>'
    text = _replace_once(text, '<?xml version="1.0"?>', f'<?xml version="1.0"?>\n{doctype}')
    return _replace_once(text, '<robot name="wip">', '<robot name="&secret;">')


def _joint_name(new: str) -> Callable[[str], str]:
    def edit(text: str) -> str:
        return _replace_once(text, 'name="left_wheel_joint"', f'name="{new}"')

    return edit


def _latin1_declared(text: str) -> str:
    text = _replace_once(text, '<?xml version="1.0"?>', '<?xml version="1.0" encoding="ISO-8859-1"?>')
    return _replace_once(text, 'name="left_wheel_joint"', 'name="rad_l\u00e9ft"')


def _two_parents(text: str) -> str:
    extra = (
        '<link name="extra"/><joint name="extra_joint" type="fixed"><parent link="extra"/>'
        '<child link="left_wheel"/></joint></robot>'
    )
    return _replace_once(text, "</robot>", extra)


def _missing_ixy(text: str) -> str:
    return _replace_once(text, 'ixx="0.01445" ixy="0" ', 'ixx="0.01445" ')


def _mimic(text: str) -> str:
    return _replace_once(
        text,
        '<joint name="right_wheel_joint" type="continuous">',
        '<joint name="right_wheel_joint" type="continuous"><mimic joint="left_wheel_joint"/>',
    )


def _revolute_locked(text: str) -> str:
    text = _replace_once(
        text, '<joint name="left_wheel_joint" type="continuous">', '<joint name="left_wheel_joint" type="revolute">'
    )
    head, tail = text.split('<joint name="left_wheel_joint" type="revolute">', 1)
    tail = _replace_once(tail, "</joint>", '<limit lower="0" upper="0" effort="10" velocity="10"/></joint>')
    return head + '<joint name="left_wheel_joint" type="revolute">' + tail


def _eccentric_wheel(text: str) -> str:
    head, tail = text.split('<link name="left_wheel">', 1)
    tail = tail.replace(
        '<origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>', '<origin xyz="0.02 0 0" rpy="1.5707963267948966 0 0"/>'
    )
    return head + '<link name="left_wheel">' + tail


def _inertia_1e308(text: str) -> str:
    return _replace_once(text, 'ixx="0.01445"', 'ixx="1e308"')


def _radius_1e300(text: str) -> str:
    return text.replace('radius="0.05"', 'radius="1e300"')


def _package_mesh(text: str) -> str:
    return _replace_once(
        text,
        '<geometry><box size="0.1 0.16 0.3"/></geometry>',
        '<geometry><mesh filename="package://wip_description/meshes/body.stl"/></geometry>',
    )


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
        _device("fake_null", 1, 3),
        ("DIR/fake_null",),
    ),
    HostileCase(
        "out_fifo",
        ("params", "--out", "DIR/fake_fifo"),
        ("fake_fifo", "is a FIFO (named pipe), not a regular file"),
        _fifo("fake_fifo"),
        ("DIR/fake_fifo",),
    ),
    HostileCase(
        "out_symlink_to_stdout",
        ("params", "--out", "DIR/fake_stdout"),
        ("fake_stdout", "not a regular file"),
        _symlink("fake_stdout", "/proc/self/fd/1"),
        ("DIR/fake_stdout",),
    ),
    HostileCase(
        "json_symlink_to_device",
        ("check", "--states", "3", "--json", "DIR/report.json"),
        ("report.json", "is a character device"),
        _symlink("report.json", "DIR/fake_null", _device("fake_null", 1, 3)),
        ("DIR/report.json", "DIR/fake_null"),
    ),
    HostileCase(
        "markdown_full_device",
        ("check", "--states", "3", "--markdown", "DIR/fake_full"),
        ("fake_full", "is a character device"),
        _device("fake_full", 1, 7),
        ("DIR/fake_full",),
    ),
    HostileCase(
        "out_dangling_symlink",
        ("urdf", "--out", "DIR/dangling.urdf"),
        ("dangling.urdf", "symbolic link to a file that does not exist"),
        _symlink("dangling.urdf", "DIR/nowhere/robot.urdf"),
        ("DIR/dangling.urdf",),
    ),
    HostileCase(
        "out_socket",
        ("params", "--out", "DIR/sock"),
        ("sock", "is a socket"),
        _socket("sock"),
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
        _both(_fifo("fifo.html"), _write("run.npz", b"previous run\n")),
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
        _write("run.npz", b"previous run\n"),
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
        _device("fake_full", 1, 7),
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
        _device("zero", 1, 5),
        ("DIR/zero",),
    ),
    HostileCase(
        "urdf_fifo",
        ("check", "--states", "3", "--urdf", "DIR/robot.urdf"),
        ("robot.urdf", "is a FIFO (named pipe), expected a URDF file"),
        _fifo("robot.urdf"),
        ("DIR/robot.urdf",),
    ),
    HostileCase(
        "params_dev_zero",
        ("simulate", "--params", "DIR/zero", *SIM_OUT),
        ("zero", "is a character device, expected a TOML parameter file"),
        _device("zero", 1, 5),
        ("DIR/zero",),
    ),
    HostileCase(
        "trajectory_dev_zero",
        ("replay", "DIR/zero", "--html", "DIR/replay.html"),
        ("zero", "is a character device, expected a trajectory file"),
        _device("zero", 1, 5),
        ("DIR/zero",),
    ),
    HostileCase(
        "trajectory_fifo",
        ("replay", "DIR/run.npz", "--html", "DIR/replay.html"),
        ("run.npz", "FIFO"),
        _fifo("run.npz"),
        ("DIR/run.npz",),
    ),
    HostileCase(
        "urdf_too_large",
        ("dynamics", "--urdf", "DIR/big.urdf"),
        ("big.urdf", "is 17825792 bytes, larger than the 16777216 bytes accepted for a URDF file"),
        _sparse("big.urdf", 17 * 1024 * 1024),
        ("DIR/big.urdf",),
    ),
    HostileCase(
        "params_too_large",
        ("params", "--params", "DIR/big.toml"),
        ("big.toml", "larger than the 1048576 bytes accepted"),
        _sparse("big.toml", 2 * 1024 * 1024),
        ("DIR/big.toml",),
    ),
    # -- URDFs the two parsers could read differently --------------------------------------------------------------
    HostileCase(
        "urdf_huge_comment_before_a_link",
        ("params", "--urdf", "DIR/comment.urdf"),
        ("comment.urdf", "malformed XML", "Comment too big"),
        _urdf("comment.urdf", _huge_comment),
        ("DIR/comment.urdf",),
    ),
    HostileCase(
        "urdf_nesting_too_deep",
        ("simulate", "--urdf", "DIR/deep.urdf", *SIM_OUT),
        ("deep.urdf", "malformed XML", "Excessive depth"),
        _urdf("deep.urdf", _deep_nesting),
        ("DIR/deep.urdf",),
    ),
    HostileCase(
        "urdf_entity_as_mass",
        ("params", "--urdf", "DIR/entity.urdf"),
        ("entity.urdf", "DOCTYPE or entity declaration: refused"),
        _urdf("entity.urdf", _entity_mass),
        ("DIR/entity.urdf",),
    ),
    HostileCase(
        "urdf_billion_laughs",
        ("check", "--states", "3", "--urdf", "DIR/laughs.urdf"),
        ("laughs.urdf", "DOCTYPE or entity declaration: refused"),
        _urdf("laughs.urdf", _billion_laughs),
        ("DIR/laughs.urdf",),
    ),
    HostileCase(
        "urdf_external_entity",
        ("dynamics", "--urdf", "DIR/xxe.urdf"),
        ("xxe.urdf", "DOCTYPE or entity declaration: refused"),
        _urdf("xxe.urdf", _external_entity),
        ("DIR/xxe.urdf",),
    ),
    HostileCase(
        "urdf_tab_in_joint_name",
        ("dynamics", "--urdf", "DIR/tab.urdf"),
        ("tab.urdf", "joint name", "whitespace or control characters"),
        _urdf("tab.urdf", _joint_name("left&#9;wheel")),
        ("DIR/tab.urdf",),
    ),
    HostileCase(
        "urdf_newline_in_joint_name",
        ("check", "--states", "3", "--urdf", "DIR/newline.urdf"),
        ("newline.urdf", "joint name", "whitespace or control characters"),
        _urdf("newline.urdf", _joint_name("left&#10;wheel")),
        ("DIR/newline.urdf",),
    ),
    HostileCase(
        "urdf_misdeclared_encoding",
        ("params", "--urdf", "DIR/latin1.urdf"),
        ("latin1.urdf", "declares encoding 'ISO-8859-1'", "expected UTF-8"),
        _urdf("latin1.urdf", _latin1_declared),
        ("DIR/latin1.urdf",),
    ),
    HostileCase(
        "urdf_utf16",
        ("params", "--urdf", "DIR/utf16.urdf"),
        ("utf16.urdf", "cannot read as UTF-8 text"),
        _write("utf16.urdf", robot_text().encode("utf-16")),
        ("DIR/utf16.urdf",),
    ),
    HostileCase(
        "urdf_link_with_two_parents",
        ("params", "--urdf", "DIR/parents.urdf"),
        ("parents.urdf", "link 'left_wheel' has two parents"),
        _urdf("parents.urdf", _two_parents),
        ("DIR/parents.urdf",),
    ),
    HostileCase(
        "urdf_inertia_missing_ixy",
        ("params", "--urdf", "DIR/ixy.urdf"),
        ("ixy.urdf", "link 'body'", "has no ixy", "all six values"),
        _urdf("ixy.urdf", _missing_ixy),
        ("DIR/ixy.urdf",),
    ),
    HostileCase(
        "urdf_mimic",
        ("simulate", "--urdf", "DIR/mimic.urdf", *SIM_OUT),
        ("mimic.urdf", "'right_wheel_joint' has <mimic>"),
        _urdf("mimic.urdf", _mimic),
        ("DIR/mimic.urdf",),
    ),
    HostileCase(
        "urdf_revolute_wheel_locked",
        ("params", "--urdf", "DIR/locked.urdf"),
        ("locked.urdf", "'left_wheel_joint' has limits [0.0, 0.0]", "make it 'continuous'"),
        _urdf("locked.urdf", _revolute_locked),
        ("DIR/locked.urdf",),
    ),
    HostileCase(
        "urdf_eccentric_wheel",
        ("params", "--urdf", "DIR/eccentric.urdf"),
        ("eccentric.urdf", "an eccentric wheel"),
        _urdf("eccentric.urdf", _eccentric_wheel),
        ("DIR/eccentric.urdf",),
    ),
    HostileCase(
        "urdf_inertia_1e308",
        ("params", "--urdf", "DIR/inertia.urdf"),
        ("inertia.urdf", "link 'body' has an inertia of 1e+308", "at most 1e+12"),
        _urdf("inertia.urdf", _inertia_1e308),
        ("DIR/inertia.urdf",),
    ),
    HostileCase(
        "urdf_radius_1e300",
        ("dynamics", "--urdf", "DIR/radius.urdf"),
        ("radius.urdf", "cylinder radius 1e+300", "<= 1e+12 m"),
        _urdf("radius.urdf", _radius_1e300),
        ("DIR/radius.urdf",),
    ),
    HostileCase(
        "params_urdf_package_mesh",
        ("params", "--urdf", "DIR/package.urdf"),
        ("package.urdf", "package://wip_description/meshes/body.stl", "--package-dir DIR"),
        _urdf("package.urdf", _package_mesh),
        ("DIR/package.urdf",),
    ),
    # -- trajectory files --------------------------------------------------------------------------------------------
    HostileCase(
        "trajectory_urdf_entry_names_a_device",
        ("replay", "DIR/run.npz", "--html", "DIR/replay.html"),
        ("run.npz", "entry 'urdf' holds no URDF text", "never a file name"),
        _trajectory("run.npz", urdf=np.array("/dev/zero")),
        ("DIR/run.npz",),
    ),
    HostileCase(
        "trajectory_urdf_entry_names_a_local_file",
        ("replay", "DIR/run.npz", "--html", "DIR/replay.html"),
        ("run.npz", "entry 'urdf' holds no URDF text"),
        _local_file_urdf("run.npz"),
        ("DIR/run.npz", "DIR/other.urdf"),
    ),
    HostileCase(
        "trajectory_zip_bomb",
        ("replay", "DIR/bomb.npz", "--html", "DIR/replay.html"),
        ("bomb.npz", "entry 'energy' decompresses to", "at most"),
        _zip_bomb("bomb.npz"),
        ("DIR/bomb.npz",),
    ),
    HostileCase(
        "trajectory_header_claims_more_than_it_holds",
        ("replay", "DIR/lies.npz", "--html", "DIR/replay.html"),
        ("lies.npz", "entry 'time' declares shape (1099511627776,)"),
        _header_lies("lies.npz"),
        ("DIR/lies.npz",),
    ),
    HostileCase(
        "trajectory_thousands_of_members",
        ("replay", "DIR/many.npz", "--html", "DIR/replay.html"),
        ("many.npz", "holds 5000 members", "at most 64"),
        _many_members("many.npz"),
        ("DIR/many.npz",),
    ),
    HostileCase(
        "trajectory_pickled_entry",
        ("replay", "DIR/pickle.npz", "--html", "DIR/replay.html"),
        ("pickle.npz", "entry 'metadata_json' holds object values"),
        _pickled("pickle.npz"),
        ("DIR/pickle.npz",),
    ),
    HostileCase(
        "trajectory_time_1e308",
        ("replay", "DIR/time.npz", "--html", "DIR/replay.html"),
        ("time.npz", "'time' holds 1e+308", "below 1e+15"),
        _trajectory("time.npz", time=_huge_value("time", 1e308)),
        ("DIR/time.npz",),
    ),
    HostileCase(
        "trajectory_q_minus_1e308",
        ("replay", "DIR/q.npz", "--html", "DIR/replay.html"),
        ("q.npz", "'q' holds 1e+308"),
        _trajectory("q.npz", q=_huge_value("q", -1e308)),
        ("DIR/q.npz",),
    ),
    HostileCase(
        "trajectory_metadata_nested_deep",
        ("replay", "DIR/meta.npz", "--html", "DIR/replay.html"),
        ("meta.npz", "nested too deeply"),
        _trajectory("meta.npz", metadata_json=np.array("[" * 100_000 + "]" * 100_000)),
        ("DIR/meta.npz",),
    ),
    # -- numbers that are finite but overflow ------------------------------------------------------------------------
    HostileCase(
        "params_400_digit_integer",
        ("params", "--params", "DIR/digits.toml"),
        ("digits.toml", "'body_mass'", "overflows double precision"),
        _write("digits.toml", _params_with("body_mass", "9" * 400)),
        ("DIR/digits.toml",),
    ),
    HostileCase(
        "params_array_nested_deep",
        ("params", "--params", "DIR/deep.toml"),
        ("deep.toml", "nested too deeply"),
        _write("deep.toml", _params_with("body_inertia", "[" * 100_000 + "]" * 100_000)),
        ("DIR/deep.toml",),
    ),
    HostileCase(
        "params_key_with_escape_sequence",
        ("params", "--params", "DIR/escape.toml"),
        ("escape.toml", "\\x1b[31mred", "one of the fields body_mass"),
        _write("escape.toml", _PARAMS + '"\\u001b[31mred" = 1.0\n'),
        ("DIR/escape.toml",),
    ),
    HostileCase(
        "params_key_with_newline",
        ("params", "--params", "DIR/newline.toml"),
        ("newline.toml", "two\\nlines"),
        _write("newline.toml", _PARAMS + '"two\\nlines" = 1.0\n'),
        ("DIR/newline.toml",),
    ),
    HostileCase(
        "params_inertia_1e308",
        ("check", "--states", "3", "--params", "DIR/inertia.toml"),
        ("inertia.toml", "'body_inertia'", "<= 1e+12"),
        _write("inertia.toml", _params_with("body_inertia", "[1e308, 1e308, 1e308]")),
        ("DIR/inertia.toml",),
    ),
    HostileCase(
        "params_gravity_1e308",
        ("dynamics", "--params", "DIR/gravity.toml"),
        ("gravity.toml", "'gravity' = 1e+308", "<= 1e+12"),
        _write("gravity.toml", _params_with("gravity", "1e308")),
        ("DIR/gravity.toml",),
    ),
    HostileCase(
        "params_radius_1e300",
        ("dynamics", "--params", "DIR/radius.toml"),
        ("radius.toml", "'wheel_radius' = 1e+300", "<= 1e+12"),
        _write("radius.toml", _params_with("wheel_radius", "1e300")),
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
        ("'--alpha0' = 2.0", "reaches the ground"),
        lambda directory: None,
    ),
]


def make_reference_trajectory(path: Path) -> None:
    """A real short run saved to ``path`` (for the tests' own positive cases)."""
    wip = wip_pin.load_wip(_default())
    save_trajectory(wip_pin.simulate(wip, InitialState(alpha=0.1), SimulationOptions(0.05, dt=0.01)), path)
