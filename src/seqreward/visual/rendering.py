"""How a frame of the learned visual distance is rendered: its cameras, field of view and scene.

A visual encoder reads frames drawn one way (:class:`RenderSpec`, saved with the model), so the
learner's and the demonstration's frames must be drawn the same way. The cameras are free
MuJoCo cameras around the humanoid's torso, the body the shipped encoders were trained on.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

CAMERA = {
    "trackbodyid": 1,
    "distance": 3.5,
    "lookat": np.array([0.25, 0.0, 1.25]),
    "elevation": -10.0,
    "azimuth": 180.0,
}
# Free cameras a frame can be rendered from. ``front`` is the release's; ``top`` looks straight
# down on the torso from 2.6 m (the arm span of both-arms-out fills its width at view 0.75), with
# the humanoid's forward axis down the image: it sees the depth the front camera cannot, and,
# unlike a side camera, neither arm hides behind the torso.
CAMERAS: dict[str, dict[str, Any]] = {
    "front": {key: CAMERA[key] for key in ("distance", "lookat", "elevation", "azimuth")},
    "top": {
        "distance": 2.6,
        "lookat": np.array([0.0, 0.0, 1.25]),
        "elevation": -90.0,
        "azimuth": 180.0,
    },
}


def camera_forward(camera: str = "front") -> np.ndarray:
    """(3,) unit vector a camera (default the release's) looks along, in the world frame
    (MuJoCo's free camera from its azimuth and elevation): the depth axis its frames cannot see."""
    check_cameras((camera,))
    preset = CAMERAS[camera]
    azimuth, elevation = np.radians(preset["azimuth"]), np.radians(preset["elevation"])
    return np.array(
        [
            np.cos(elevation) * np.cos(azimuth),
            np.cos(elevation) * np.sin(azimuth),
            np.sin(elevation),
        ]
    )


SCENES = ("fast", "reflective")
DEFAULT_FOVY = 45.0  # MuJoCo's default free-camera field of view (degrees)


def check_cameras(cameras: tuple[str, ...]) -> tuple[str, ...]:
    """``cameras`` as a tuple, validated: one or more distinct names of :data:`CAMERAS`."""
    if isinstance(cameras, str):
        cameras = tuple(name for name in cameras.split("+") if name)
    cameras = tuple(cameras)
    unknown = [name for name in cameras if name not in CAMERAS]
    if not cameras or unknown or len(set(cameras)) != len(cameras):
        raise ValueError(
            f"cameras must be distinct names from {', '.join(CAMERAS)} (e.g. front+top), "
            f"got {'+'.join(cameras) or 'none'}."
        )
    return cameras


@dataclass(frozen=True)
class RenderSpec:
    """How a frame is rendered: what the visual encoder reads, so that no pixel is discarded.
    The defaults are the shipped default encoder's frames.

    Attributes:
        size: square frame side in pixels.
        view: the camera's field of view as a fraction of the default one (``tan`` of the half
            angle scaled): 0.75 shows exactly the central 75% of the default frame, what a 0.75
            centre crop of it would keep.
        scene: ``fast`` (no floor reflection, skybox or haze; coarser capsule tessellation: the
            fastest path measured) or ``reflective`` (the model's own look, as gymnasium renders
            it with shadows and multisampling off: the first shipped encoder's frames).
        cameras: the views of a frame, names of :data:`CAMERAS` (``"front+top"`` is accepted):
            a frame is ``(size, size * len(cameras), 3)``, the views side by side in this order.
    """

    size: int = 64
    view: float = 0.75
    scene: str = "fast"
    cameras: tuple[str, ...] = ("front", "top")

    def __post_init__(self) -> None:
        if int(self.size) < 16:
            raise ValueError(f"render size must be >= 16 pixels, got {self.size}.")
        if not 0.1 <= float(self.view) <= 1.0:
            raise ValueError(
                f"view must be in [0.1, 1] (fraction of the field of view), got {self.view}."
            )
        if self.scene not in SCENES:
            raise ValueError(f"unknown scene {self.scene!r}; valid scenes are {', '.join(SCENES)}.")
        object.__setattr__(self, "cameras", check_cameras(self.cameras))

    def env_kwargs(self) -> dict[str, Any]:
        """The :class:`HumanoidSequenceEnv` arguments that render this way."""
        return {
            "width": self.size,
            "height": self.size,
            "view": self.view,
            "scene": self.scene,
            "cameras": self.cameras,
        }
