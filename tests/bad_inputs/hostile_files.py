"""Builders of the hostile files of ``hostile.py``: each returns a ``prepare(directory)`` that makes one file.

Device nodes, FIFOs, sockets and links are made inside the given directory
only (a test's ``tmp_path``), never in ``/dev``.
"""

from __future__ import annotations

import io
import os
import socket
import stat
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

import wip_pin
from wip_pin.simulation.simulate import InitialState, SimulationOptions
from wip_pin.simulation.trajectory import write_trajectory

#: Size the zip bomb's member decompresses to [bytes]: past the 512 MiB a
#: trajectory may hold, and not far below the memory limit.
BOMB_BYTES = 768 * 1024 * 1024


def robot_text(**changes: float) -> str:
    """The default robot's URDF text."""
    return wip_pin.build_urdf(
        wip_pin.WipParameters.default().with_values(**changes) if changes else default_parameters()
    )


def default_parameters() -> wip_pin.WipParameters:
    return wip_pin.WipParameters.default()


def _replace_once(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def make_write(name: str, content: str | bytes) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        data = content.encode("utf-8") if isinstance(content, str) else content
        (directory / name).write_bytes(data)

    return prepare


def make_urdf(name: str, edit: Callable[[str], str]) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        (directory / name).write_text(edit(robot_text()))

    return prepare


def make_device(name: str, major: int, minor: int) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        os.mknod(directory / name, 0o666 | stat.S_IFCHR, os.makedev(major, minor))

    return prepare


def make_fifo(name: str) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        os.mkfifo(directory / name)

    return prepare


def make_symlink(name: str, target: str, then: Callable[[Path], None] | None = None) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        if then is not None:
            then(directory)
        os.symlink(target.replace("DIR/", f"{directory}/"), directory / name)

    return prepare


def make_socket(name: str) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        server.bind(str(directory / name))
        server.close()  # the socket node stays

    return prepare


def make_sparse(name: str, size: int) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        with open(directory / name, "wb") as stream:
            stream.truncate(size)

    return prepare


def make_all(*steps: Callable[[Path], None]) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        for step in steps:
            step(directory)

    return prepare


# -- trajectory files ----------------------------------------------------------------------------------------------


def _run_contents() -> dict[str, np.ndarray]:
    """The entries of a real short run's trajectory file."""
    wip = wip_pin.load_wip(default_parameters())
    trajectory = wip_pin.simulate(wip, InitialState(alpha=0.1), SimulationOptions(0.05, dt=0.01))
    buffer = io.BytesIO()
    write_trajectory(trajectory, buffer)
    buffer.seek(0)
    with np.load(buffer, allow_pickle=False) as npz:
        return {key: npz[key] for key in npz.files}


def make_trajectory(name: str, **changes) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        contents = {**_run_contents(), **changes}
        np.savez_compressed(directory / name, **{k: v() if callable(v) else v for k, v in contents.items()})

    return prepare


def make_zip_bomb(name: str) -> Callable[[Path], None]:
    """A real run with one entry replaced by 768 MiB of zeros, deflated to 3.5 MB.

    Deflate level 1: the file is a few MB either way, and level 1 builds it
    four times faster than the default level.
    """

    def prepare(directory: Path) -> None:
        contents = _run_contents()
        path = directory / name
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as archive:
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


def make_header_lies(name: str) -> Callable[[Path], None]:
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


def make_many_members(name: str) -> Callable[[Path], None]:
    def prepare(directory: Path) -> None:
        with zipfile.ZipFile(directory / name, "w") as archive:
            for i in range(5000):
                archive.writestr(f"x{i}.npy", b"")

    return prepare


def make_pickled(name: str) -> Callable[[Path], None]:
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


def make_huge_value(key: str, value: float):
    def change():
        contents = _run_contents()
        array = contents[key].copy()
        array.flat[len(array) // 2] = value
        if key == "time":
            array[-1] = value  # still increasing
        return array

    return change


def make_local_file_urdf(name: str) -> Callable[[Path], None]:
    """A trajectory whose 'urdf' entry names a local URDF file instead of holding its text."""

    def prepare(directory: Path) -> None:
        (directory / "other.urdf").write_text(robot_text())
        make_trajectory(name, urdf=np.array(str(directory / "other.urdf")))(directory)

    return prepare


# -- URDF edits ----------------------------------------------------------------------------------------------------

_FIXED_3KG_LINK = """
  <link name="battery">
    <inertial><origin xyz="0 0 0.1"/><mass value="3.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="battery_mount" type="fixed"><parent link="body"/><child link="battery"/></joint>
</robot>"""


def make_huge_comment(text: str) -> str:
    return _replace_once(text, "</robot>", "<!-- " + "x" * (11 * 1024 * 1024) + " -->" + _FIXED_3KG_LINK)


def make_deep_nesting(text: str) -> str:
    return _replace_once(text, "</robot>", "<a>" * 300 + "</a>" * 300 + _FIXED_3KG_LINK)


def make_entity_mass(text: str) -> str:
    text = _replace_once(text, '<?xml version="1.0"?>', '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY m "1.5">]>')
    return _replace_once(text, '<mass value="1.5"/>', '<mass value="&m;"/>')


def make_billion_laughs(text: str) -> str:
    entities = '<!ENTITY l0 "lol">' + "".join(f'<!ENTITY l{i} "{f"&l{i - 1};" * 10}">' for i in range(1, 10))
    text = _replace_once(text, '<?xml version="1.0"?>', f'<?xml version="1.0"?>\n<!DOCTYPE robot [{entities}]>')
    return _replace_once(text, '<robot name="wip">', '<robot name="wip"><!-- &l9; -->')


def make_external_entity(text: str) -> str:
    doctype = '<!DOCTYPE robot [<!ENTITY secret SYSTEM "file:///etc/hostname">]>'
    text = _replace_once(text, '<?xml version="1.0"?>', f'<?xml version="1.0"?>\n{doctype}')
    return _replace_once(text, '<robot name="wip">', '<robot name="&secret;">')


def make_joint_name(new: str) -> Callable[[str], str]:
    def edit(text: str) -> str:
        return _replace_once(text, 'name="left_wheel_joint"', f'name="{new}"')

    return edit


def make_latin1_declared(text: str) -> str:
    text = _replace_once(text, '<?xml version="1.0"?>', '<?xml version="1.0" encoding="ISO-8859-1"?>')
    return _replace_once(text, 'name="left_wheel_joint"', 'name="rad_l\u00e9ft"')


def make_two_parents(text: str) -> str:
    extra = (
        '<link name="extra"/><joint name="extra_joint" type="fixed"><parent link="extra"/>'
        '<child link="left_wheel"/></joint></robot>'
    )
    return _replace_once(text, "</robot>", extra)


def make_missing_ixy(text: str) -> str:
    return _replace_once(text, 'ixx="0.01445" ixy="0" ', 'ixx="0.01445" ')


def make_mimic(text: str) -> str:
    return _replace_once(
        text,
        '<joint name="right_wheel_joint" type="continuous">',
        '<joint name="right_wheel_joint" type="continuous"><mimic joint="left_wheel_joint"/>',
    )


def make_revolute_locked(text: str) -> str:
    text = _replace_once(
        text, '<joint name="left_wheel_joint" type="continuous">', '<joint name="left_wheel_joint" type="revolute">'
    )
    head, tail = text.split('<joint name="left_wheel_joint" type="revolute">', 1)
    tail = _replace_once(tail, "</joint>", '<limit lower="0" upper="0" effort="10" velocity="10"/></joint>')
    return head + '<joint name="left_wheel_joint" type="revolute">' + tail


def make_eccentric_wheel(text: str) -> str:
    head, tail = text.split('<link name="left_wheel">', 1)
    tail = tail.replace(
        '<origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>', '<origin xyz="0.02 0 0" rpy="1.5707963267948966 0 0"/>'
    )
    return head + '<link name="left_wheel">' + tail


def make_inertia_1e308(text: str) -> str:
    return _replace_once(text, 'ixx="0.01445"', 'ixx="1e308"')


def make_radius_1e300(text: str) -> str:
    return text.replace('radius="0.05"', 'radius="1e300"')


def make_package_mesh(text: str) -> str:
    return _replace_once(
        text,
        '<geometry><box size="0.1 0.16 0.3"/></geometry>',
        '<geometry><mesh filename="package://wip_description/meshes/body.stl"/></geometry>',
    )
