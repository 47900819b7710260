"""Poses of scene nodes over the frames, and their meshcat animation.

A :class:`NodeTrack` holds where one meshcat node is at every frame
(position, orientation, scale, in its parent's frame). The same tracks drive
the live viewer (one ``set_transform`` per node and frame) and the
standalone page (one three.js keyframe track per property), so both show the
same motion.

The animation is lowered to compact three.js keyframe tracks: ``times`` and
``values`` as msgpack typed arrays (Float32Array, which the viewer's decoder
turns into typed arrays) instead of meshcat's one ``{time, value}`` map per
key, which takes twice the room.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import umsgpack
from meshcat.animation import Animation, AnimationClip
from meshcat.commands import SetAnimation
from meshcat.path import Path

#: msgpack extension code of a Float32Array in meshcat's viewer.
FLOAT32_EXT = 0x17
#: Scene-tree node that holds the animation in meshcat's server. meshcat puts
#: it on the root, which its server sends first to a browser that connects
#: later, before the objects it animates exist; a node created after the
#: scene is sent after it.
ANIMATION_NODE = "/wip_pin_animation"


@dataclass(frozen=True)
class NodeTrack:
    """Pose of one meshcat node at every frame, in its parent's frame.

    Attributes:
        path: Node path below the visualizer's root (``/meshcat``).
        position: (K, 3) [m].
        quaternion: (K, 4) (x, y, z, w) unit quaternions, or None for a
            node that only translates.
        scale: (K, 3) scale factors [-], or None for unit scale.
    """

    path: str
    position: np.ndarray
    quaternion: np.ndarray | None = None
    scale: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.position.shape[0])

    def matrix(self, k: int) -> np.ndarray:
        """The node's homogeneous transform (4, 4) at frame ``k``."""
        T = np.eye(4)
        if self.quaternion is not None:
            T[:3, :3] = pin.Quaternion(np.asarray(self.quaternion[k], dtype=float)).toRotationMatrix()
        if self.scale is not None:
            T[:3, :3] = T[:3, :3] * self.scale[k][None, :]
        T[:3, 3] = self.position[k]
        return T


def continuous_quaternions(quaternions: np.ndarray) -> np.ndarray:
    """(K, 4) quaternions with signs chosen so consecutive ones have a positive dot product."""
    out = np.array(quaternions, dtype=float)
    for k in range(1, len(out)):
        if out[k] @ out[k - 1] < 0.0:
            out[k] = -out[k]
    return out


class TypedKeyframeTrack:
    """A three.js keyframe track with typed-array times and values (see module docstring)."""

    __slots__ = ("jstype", "name", "times", "values")

    def __init__(self, name: str, jstype: str, times: np.ndarray, values: np.ndarray):
        self.name = name
        self.jstype = jstype
        self.times = np.asarray(times, dtype=np.float32)
        self.values = np.ascontiguousarray(values, dtype=np.float32)

    def lower(self) -> dict:
        """The track as the viewer's three.js loader reads it."""
        return {
            "name": "." + self.name,
            "type": self.jstype,
            "times": umsgpack.Ext(FLOAT32_EXT, self.times.tobytes()),
            "values": umsgpack.Ext(FLOAT32_EXT, self.values.tobytes()),
        }


def build_animation(tracks: list[NodeTrack], times: np.ndarray, fps: float, root: tuple[str, ...] = ("meshcat",)):
    """A meshcat ``Animation`` playing ``tracks`` at ``times``.

    Args:
        tracks: Node tracks (one row per frame).
        times: (K,) frame instants [s] from the start.
        fps: Clip frame rate: keyframe times are stored in frames (t fps).
        root: Path of the visualizer the track paths are relative to.

    Returns:
        The ``meshcat.animation.Animation``.
    """
    animation = Animation(default_framerate=fps)
    frames = np.asarray(times, dtype=float) * fps
    for track in tracks:
        clip = AnimationClip(fps=fps)
        clip.tracks["position"] = TypedKeyframeTrack("position", "vector3", frames, track.position)
        if track.quaternion is not None:
            clip.tracks["quaternion"] = TypedKeyframeTrack("quaternion", "quaternion", frames, track.quaternion)
        if track.scale is not None:
            clip.tracks["scale"] = TypedKeyframeTrack("scale", "vector3", frames, track.scale)
        path = root + tuple(p for p in track.path.split("/") if p)
        animation.clips[Path(path)] = clip
    return animation


class SetAnimationAfterScene(SetAnimation):
    """meshcat's ``set_animation`` command, filed under :data:`ANIMATION_NODE`."""

    __slots__ = ()

    def lower(self) -> dict:
        """The command, with the path of the node that keeps it."""
        data = super().lower()
        data["path"] = ANIMATION_NODE
        return data


class TrackedScene:
    """What every replay scene does with its node tracks: place them at a frame, animate them, say how long.

    A subclass sets ``tracks`` (one :class:`NodeTrack` per node), ``times`` (the frame times [s], from 0)
    and ``fps`` [1/s].
    """

    tracks: list[NodeTrack]
    times: np.ndarray
    fps: float

    def show_frame(self, visualizer, k: int) -> None:
        """Place every node at frame ``k`` (one ``set_transform`` each)."""
        for track in self.tracks:
            visualizer[track.path].set_transform(track.matrix(k))

    def animation(self):
        """The motion as a meshcat ``Animation`` (clip time = replay time from its start)."""
        return build_animation(self.tracks, self.times, self.fps)

    @property
    def duration(self) -> float:
        """Length of the replay [s]."""
        return float(self.times[-1])


__all__ = [
    "TrackedScene",
    "ANIMATION_NODE",
    "NodeTrack",
    "SetAnimationAfterScene",
    "TypedKeyframeTrack",
    "build_animation",
    "continuous_quaternions",
]
