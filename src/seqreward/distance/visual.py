"""Visual distance between encoded frames (paper eq. 5).

Frames are first encoded by :class:`seqreward.visual.VisualEncoder` into (..., 55) arrays:
predicted torso-relative geom positions (54) and the uncertainty u(z) of eq. (4) (1).
"""

from __future__ import annotations

import numpy as np

from seqreward.distance.pose import ARM_GEOMS, pose_distance

N_GEOMS = 18
ENCODING_DIM = 3 * N_GEOMS + 1  # geom positions, then the uncertainty


def split_encoding(encoding: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(..., 55) -> (geom positions (..., 18, 3), uncertainty (...,))."""
    encoding = np.asarray(encoding)
    if encoding.shape[-1] != ENCODING_DIM:
        raise ValueError(
            "visual encodings are (..., 55) arrays (18x3 geoms, then the uncertainty), got "
            f"shape {encoding.shape}."
        )
    joints = encoding[..., :-1].reshape(*encoding.shape[:-1], N_GEOMS, 3)
    return joints, encoding[..., -1]


def visual_distance(
    learner: np.ndarray, demo: np.ndarray, geoms: slice = ARM_GEOMS, scale: bool = True
) -> np.ndarray:
    """Eq. (5): ``u(z_L) u(z_D) ||j_L - j_D||`` between predicted geom positions.

    Args:
        learner: (..., T, 55) learner encodings.
        demo: (M, 55) demonstration encodings.
        geoms: geoms in the distance (arms by default, as the state distance).
        scale: multiply by both uncertainties (False: the plain joint distance d_j).

    Returns:
        (..., T, M) costs.
    """
    joints_l, u_l = split_encoding(learner)
    joints_d, u_d = split_encoding(demo)
    cost = pose_distance(joints_l, joints_d, geoms)
    if scale:
        cost = cost * u_l[..., :, None] * u_d[None, :]
    return cost


def uncertainty(
    recon_loss: np.ndarray, mean: float, std: float, k_sigma: float = 2.0, epsilon: float = 1.0
) -> np.ndarray:
    """Eq. (4): ``epsilon`` where the reconstruction loss is below the offline mean, else
    ``1 - exp(-(L - mean)^2 / (2 (std k_sigma)^2)) + epsilon``; values in [epsilon, 1 + epsilon).

    Args:
        recon_loss: (...,) autoencoder reconstruction losses.
        mean, std: the loss's mean and standard deviation on the offline (training) frames.
    """
    loss = np.asarray(recon_loss, dtype=np.float64)
    above = 1.0 - np.exp(-np.square(loss - mean) / (2.0 * (std * k_sigma) ** 2)) + epsilon
    return np.where(loss < mean, epsilon, above)


def encoding_confidence(encodings: np.ndarray, epsilon: float = 1.0) -> np.ndarray:
    """(..., T, 55) -> (..., T): the release's confidence ``1 - (u - epsilon)`` in (0, 1], 1 in
    distribution; multiplies each step's reward after matching (the alternative to eq. 5)."""
    return 1.0 - (split_encoding(encodings)[1].astype(np.float64) - epsilon)
