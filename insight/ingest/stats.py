"""lerobot's per-episode stats of a video feature, the same numbers in a quarter of the time.

lerobot's `get_feature_stats` casts the sampled pixels to float32 and histograms each channel into
5000 bins by sorting it, and its running stats take every mean twice: for a 64x64 camera that took
two thirds as long as encoding the video. Pixels are bytes, so a channel's min, max and histogram
follow from its 256 value counts; only the means need every pixel, summed in lerobot's order and
precision (a float32 running sum over frames, rows, columns), which `np.cumsum` does without the
detour.
`tests/ingest/test_stats.py` checks equality with lerobot's function, dtypes included.
"""

from __future__ import annotations

import numpy as np

#: lerobot's RunningQuantileStats defaults
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)
BINS = 5000
#: the stats of a feature, in lerobot's order
STAT_KEYS = ("min", "max", "mean", "std", "count", *(f"q{int(q * 100):02d}" for q in QUANTILES))


def _quantile(hist: np.ndarray, edges: np.ndarray, target: float) -> np.floating:
    """The value below which `target` of the histogram's counts lie, interpolated in its bin."""
    cumsum = np.cumsum(hist)
    i = int(np.searchsorted(cumsum, target))
    if i == 0:
        return edges[0]
    if i >= len(cumsum):
        return edges[-1]
    before = cumsum[i - 1]
    inside = cumsum[i] - before
    if inside == 0:
        return edges[i]
    return edges[i] + (target - before) / inside * (edges[i + 1] - edges[i])


def _channel(values: np.ndarray) -> dict[str, np.floating]:
    """Stats of one channel's pixels (uint8, in lerobot's order), as its running stats give
    them."""
    counts = np.bincount(values, minlength=256)
    seen = np.flatnonzero(counts)
    lo, hi = np.float32(seen[0]), np.float32(seen[-1])
    x = values.astype(np.float32)
    n = np.intp(len(values))
    mean = np.float32(np.cumsum(x)[-1] / n)
    mean_sq = np.float32(np.cumsum(x * x)[-1] / n)
    edges = np.linspace(lo - 1e-10, hi + 1e-10, BINS + 1)
    hist = np.histogram(seen.astype(np.float32), edges, weights=counts[seen])[0]
    out = {
        "min": lo,
        "max": hi,
        "mean": mean,
        "std": np.sqrt(np.maximum(0, mean_sq - mean**2)),
    }
    for q, key in zip(QUANTILES, STAT_KEYS[5:], strict=True):
        out[key] = _quantile(hist, edges, q * len(values))
    return out


def image_stats(frames: np.ndarray) -> dict[str, np.ndarray]:
    """(N, H, W, 3) uint8 frames -> per-channel stats in [0, 1] over lerobot's sampled frames,
    shaped (3, 1, 1), count = frames sampled: lerobot's `compute_episode_stats` for a video."""
    from lerobot.datasets.compute_stats import auto_downsample_height_width, sample_indices

    picked = frames[sample_indices(len(frames))]
    # each channel as lerobot lays it out (frames, rows, columns), downsampled by its rule
    channels = [
        _channel(auto_downsample_height_width(picked[..., c]).ravel())
        for c in range(picked.shape[-1])
    ]
    return {
        k: np.array([len(picked)])
        if k == "count"
        else np.array([ch[k] for ch in channels]).reshape(-1, 1, 1) / 255.0
        for k in STAT_KEYS
    }
