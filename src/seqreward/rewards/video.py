"""RoboCLIP-style reward: one similarity between whole videos, paid at the episode's last step.

RoboCLIP (Sontakke et al., 2023) embeds the learner's episode and the demonstration with a
pretrained video-language model (S3D) and pays their similarity as a sparse final reward. S3D's
weights are not available offline, so the default embedding here is the time-average of our
visual encoder's backbone features; any ``embed`` callable can be plugged in.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

VideoEmbedding = Callable[[np.ndarray], np.ndarray]


class VideoSimilarityReward:
    """Sparse reward ``scale * cos(embed(learner video), embed(demo video))`` at the last step.

    Args:
        demo_frames: (M, H, W, 3) uint8 demonstration video.
        embed: ``videos (B, T, H, W, 3) -> embeddings (B, D)``.
        scale: multiplies the similarity.
    """

    def __init__(self, demo_frames: np.ndarray, embed: VideoEmbedding, scale: float = 1.0) -> None:
        self.embed = embed
        self.scale = float(scale)
        self.demo_embedding = _unit(np.asarray(embed(np.asarray(demo_frames)[None]))[0])

    def __call__(self, frames: np.ndarray) -> np.ndarray:
        """frames (B, T, H, W, 3) -> rewards (B, T): zero except the last step."""
        frames = np.asarray(frames)
        rewards = np.zeros(frames.shape[:2])
        embeddings = _unit(np.asarray(self.embed(frames), dtype=np.float64))
        rewards[:, -1] = self.scale * embeddings @ self.demo_embedding
        return rewards


def _unit(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    return x / np.maximum(np.linalg.norm(x, axis=-1, keepdims=True), 1e-12)


def time_pooled_features(encoder) -> VideoEmbedding:
    """The default video embedding: a :class:`~seqreward.visual.VisualEncoder`'s backbone
    features averaged over time, ``(B, T, H, W, 3) -> (B, d)``."""

    def embed(videos: np.ndarray) -> np.ndarray:
        return encoder.features(videos).mean(axis=1)

    return embed
