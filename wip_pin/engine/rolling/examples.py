"""The wheeled robots the engine is validated on, from installed description packages.

TIAGo's base (example-robot-data's ``tiago.urdf``: PMB2, two driven wheels,
casters fixed) on a planar root, and Upkie (PyPI ``upkie-description``) on
a free-flyer, whole or with its legs locked by ``pin.buildReducedModel``.
"""

from __future__ import annotations

import sysconfig
from pathlib import Path

import pinocchio as pin

from wip_pin.engine.rolling.model import RollingModel, load_rolling_model
from wip_pin.exceptions import UrdfError

#: TIAGo's driven wheels; its casters are fixed joints in tiago.urdf.
TIAGO_WHEEL_JOINTS = ("wheel_left_joint", "wheel_right_joint")

#: Upkie's leg joints (locked in the locked-legs variant).
UPKIE_LEG_JOINTS = ("left_hip", "left_knee", "right_hip", "right_knee")


def example_robot_data_dir() -> Path:
    """``<site-packages>/cmeel.prefix/share/example-robot-data/robots`` (example-robot-data 6 ships data only)."""
    candidate = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
    if not candidate.is_dir():
        raise UrdfError(
            str(candidate), "example-robot-data's robots are not installed (pip install example-robot-data)"
        )
    return candidate


def tiago_urdf() -> Path:
    """Path of example-robot-data's ``tiago.urdf``."""
    path = example_robot_data_dir() / "tiago_description" / "robots" / "tiago.urdf"
    if not path.is_file():
        raise UrdfError(str(path), "TIAGo's URDF is missing from example-robot-data")
    return path


def upkie_urdf() -> Path:
    """Path of ``upkie-description``'s ``upkie.urdf``."""
    try:
        import upkie_description
    except ImportError:
        raise UrdfError("upkie-description", "not installed (pip install upkie-description)") from None
    return Path(upkie_description.URDF_PATH)


def load_tiago() -> RollingModel:
    """TIAGo on a planar root, its two driven wheels rolling."""
    return load_rolling_model(tiago_urdf(), wheels=list(TIAGO_WHEEL_JOINTS), root="planar")


def load_upkie(legs: str = "free") -> RollingModel:
    """Upkie on a free-flyer; ``legs="locked"`` locks hips and knees at zero (``pin.buildReducedModel``)."""
    path = upkie_urdf()
    if legs == "free":
        return load_rolling_model(path)
    text = path.read_text(encoding="utf-8")
    full = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
    locked = [full.getJointId(name) for name in UPKIE_LEG_JOINTS]
    reduced = pin.buildReducedModel(full, locked, pin.neutral(full))
    return load_rolling_model(reduced, geometry=text)


__all__ = [
    "TIAGO_WHEEL_JOINTS",
    "UPKIE_LEG_JOINTS",
    "example_robot_data_dir",
    "load_tiago",
    "load_upkie",
    "tiago_urdf",
    "upkie_urdf",
]
