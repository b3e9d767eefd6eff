"""The fast image stats are lerobot's, number for number and dtype for dtype."""

from __future__ import annotations

import numpy as np
import pytest
from lerobot.datasets.compute_stats import (
    auto_downsample_height_width,
    get_feature_stats,
    sample_indices,
)

from insight.ingest.stats import image_stats

RNG = np.random.default_rng(0)


def _lerobot(frames: np.ndarray) -> dict[str, np.ndarray]:
    """What lerobot's `compute_episode_stats` computes for a video feature of these frames."""
    picked = sample_indices(len(frames))
    imgs = np.stack([auto_downsample_height_width(frames[i].transpose(2, 0, 1)) for i in picked])
    stats = get_feature_stats(imgs, axis=(0, 2, 3), keepdims=True)
    return {k: v if k == "count" else np.squeeze(v / 255.0, axis=0) for k, v in stats.items()}


@pytest.mark.parametrize(
    "frames",
    [
        RNG.integers(0, 256, (100, 64, 64, 3), dtype=np.uint8),
        RNG.normal(128, 40, (700, 24, 32, 3)).clip(0, 255).astype(np.uint8),  # 100+ sampled
        RNG.integers(0, 256, (6, 320, 310, 3), dtype=np.uint8),  # downsampled
        RNG.integers(100, 104, (9, 5, 7, 3), dtype=np.uint8),  # few values
        np.full((3, 4, 4, 3), 7, np.uint8),  # constant
        np.zeros((1, 2, 2, 3), np.uint8),
    ],
    ids=["random", "many-frames", "large", "narrow", "constant", "black"],
)
def test_image_stats_are_lerobots(frames):
    ref, ours = _lerobot(frames), image_stats(frames)
    assert list(ours) == list(ref)
    for k, v in ref.items():
        assert ours[k].dtype == v.dtype and ours[k].shape == v.shape, k
        np.testing.assert_array_equal(ours[k], v, err_msg=k)
