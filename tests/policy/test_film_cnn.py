"""The film_cnn parts: stable label hashing, keypoints that find a spot, exact pixel shifts, a
state orientation without the euler singularity, and LeRobot finding the plugin policy and
processors by its registered type."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import torch
from lerobot.configs import FeatureType, NormalizationMode, PolicyFeature
from lerobot.policies.factory import get_policy_class, make_policy_config, make_pre_post_processors

from insight import rotations
from insight.policy.build import load_config
from insight.policy.film_cnn.modeling_film_cnn import (
    SpatialSoftmax,
    label_tokens,
    random_shift,
    state_features,
)


def test_label_tokens_are_stable_and_share_words():
    a = label_tokens("Move gripper to the block", 4096)
    assert a == label_tokens("move gripper to the block", 4096)  # crc32, not Python's salted hash()
    assert len(a) == 5 + 4  # words + adjacent pairs
    b = label_tokens("move gripper to the target", 4096)
    assert set(a) & set(b) and set(a) != set(b)
    assert label_tokens("", 16) == [0]


def test_spatial_softmax_finds_the_hot_pixel():
    maps = torch.zeros(1, 1, 16, 16)
    maps[0, 0, 4, 12] = 50.0  # row 4, column 12
    x, y = SpatialSoftmax()(maps)[0].tolist()
    assert abs(x - (-1 + 2 * 12 / 15)) < 1e-3 and abs(y - (-1 + 2 * 4 / 15)) < 1e-3


def test_keypoint_moments_read_which_way_a_bar_lies():
    """A bar's orientation comes out as the double angle: the same for t and t + 180 degrees,
    opposite for t and t + 90 (what the grasp yaw of a parallel gripper needs)."""
    ys, xs = torch.meshgrid(torch.linspace(-1, 1, 32), torch.linspace(-1, 1, 32), indexing="ij")

    def bar(deg: float) -> torch.Tensor:
        t = torch.tensor(deg).deg2rad()
        along, across = xs * t.cos() + ys * t.sin(), -xs * t.sin() + ys * t.cos()
        return (-((along / 0.5) ** 2) - (across / 0.1) ** 2)[
            None, None
        ] * 4.0  # logits of an elongated spot

    out = SpatialSoftmax(moments=True)
    for deg in (0.0, 30.0, 75.0, -60.0):
        spread, a, c = out(bar(deg))[0, 2:].tolist()
        assert abs(0.5 * torch.atan2(torch.tensor(c), torch.tensor(a)).rad2deg().item() - deg) < 2.0
        assert a * a + c * c > 0.5 and spread > 0.05  # elongated, not a point
    assert torch.allclose(out(bar(20.0)), out(bar(200.0)), atol=1e-4)
    assert torch.allclose(out(bar(20.0))[0, 3:], -out(bar(110.0))[0, 3:], atol=1e-3)
    assert SpatialSoftmax()(bar(0.0)).shape == (1, 2)


def test_random_shift_moves_whole_pixels_with_replicated_edges():
    torch.manual_seed(0)
    img = torch.zeros(64, 1, 8, 8)
    img[:, 0, 4, 4] = 1.0
    out = random_shift(img, 2)
    assert out.shape == img.shape
    spots = [tuple((o[0] == 1).nonzero()[0].tolist()) for o in out]
    assert all(abs(r - 4) <= 2 and abs(c - 4) <= 2 for r, c in spots)
    assert len(set(spots)) > 10  # different shifts per sample
    ramp = torch.arange(8.0).repeat(8, 1)[None, None]
    shifted = random_shift(ramp, 3)
    assert shifted.min() >= 0 and shifted.max() <= 7  # edges repeat, no zeros padded in


def test_lerobot_builds_film_cnn_from_its_type():
    cfg = make_policy_config(
        "film_cnn",
        device="cpu",
        conv_channels=[8, 8],
        num_keypoints=4,
        hidden_dim=16,
        input_features={
            "observation.images.scene": PolicyFeature(FeatureType.VISUAL, (3, 32, 32)),
            "observation.state": PolicyFeature(FeatureType.STATE, (7,)),
        },
        output_features={"action": PolicyFeature(FeatureType.ACTION, (8,))},
    )
    policy = get_policy_class("film_cnn")(cfg)
    stats = {
        "observation.state": {"mean": torch.zeros(7), "std": torch.ones(7)},
        "action": {"mean": torch.zeros(8), "std": torch.ones(8)},
    }
    pre, post = make_pre_post_processors(cfg, dataset_stats=stats)
    batch = pre(
        {
            "observation.images.scene": torch.rand(3, 32, 32),
            "observation.state": torch.zeros(7),
            "task": "close gripper",
        }
    )
    first = post(policy.select_action(batch))
    assert first.shape == (1, 8)
    queued = [policy.select_action(batch) for _ in range(cfg.n_action_steps - 1)]
    assert len(policy._queue) == 0 and len(queued) == cfg.n_action_steps - 1


def test_state_far_outside_the_training_range_reads_as_its_edge():
    """A normalized state 150 std out (a flip's pitch in pick-and-place units) acts like one 5 std
    out."""
    torch.manual_seed(0)
    features = dict(
        input_features={
            "observation.images.scene": PolicyFeature(FeatureType.VISUAL, (3, 16, 16)),
            "observation.state": PolicyFeature(FeatureType.STATE, (7,)),
        },
        output_features={"action": PolicyFeature(FeatureType.ACTION, (8,))},
    )
    img = torch.rand(1, 3, 16, 16)

    def chunk(policy, pitch: float) -> torch.Tensor:
        state = torch.zeros(1, 7)
        state[0, 4] = pitch
        return policy.predict_action_chunk(
            {"observation.images.scene": img, "observation.state": state, "task": "lower gripper"}
        )

    for clip in (5.0, None):
        cfg = make_policy_config(
            "film_cnn",
            device="cpu",
            conv_channels=[4],
            num_keypoints=2,
            hidden_dim=8,
            state_clip=clip,
            **features,
        )
        policy = get_policy_class("film_cnn")(cfg)
        same = torch.allclose(chunk(policy, 150.0), chunk(policy, 5.0))
        assert same == (clip is not None)
        assert not torch.allclose(
            chunk(policy, 2.0), chunk(policy, 0.0)
        )  # inside the range it still counts


def test_matrix_state_is_one_orientation_where_euler_angles_are_degenerate():
    """A level gripper (pitch -90 deg) jittering by 0.1 deg reads roll/yaw tens of degrees apart;
    its matrix features stay within the jitter and equal the rotation matrix's first columns."""
    rng = np.random.default_rng(0)
    level = rotations.quat_from_euler_xyz(math.pi, -math.pi / 2, 0.0)
    quats = [
        rotations.quat_mul(level, rotations.quat_from_rotvec(rng.normal(0, 1e-3, 3)))
        for _ in range(20)
    ]
    eulers = np.array([rotations.euler_xyz(q) for q in quats])
    assert np.ptp(eulers[:, 0]) > 0.5 and np.ptp(eulers[:, 2]) > 0.5  # degenerate angles
    state = torch.tensor(
        np.c_[np.full((20, 3), 0.1), eulers, np.full(20, 0.4)], dtype=torch.float32
    )
    feats = state_features(state).double().numpy()
    assert feats.shape == (20, 10)
    for f, q in zip(feats, quats, strict=True):
        m = rotations.quat_to_mat(q)
        assert np.allclose(f[3:9], np.r_[m[:, 0], m[:, 1]], atol=1e-5)
        assert np.allclose(f[:3], 1.0, atol=1e-6) and abs(f[9] - 0.4) < 1e-6
    assert np.ptp(feats[:, 3:9], axis=0).max() < 0.02


def test_matrix_state_config_reads_the_raw_state_and_round_trips(tmp_path):
    features = dict(
        input_features={
            "observation.images.scene": PolicyFeature(FeatureType.VISUAL, (3, 16, 16)),
            "observation.state": PolicyFeature(FeatureType.STATE, (7,)),
        },
        output_features={"action": PolicyFeature(FeatureType.ACTION, (8,))},
    )
    small = dict(device="cpu", conv_channels=[4], num_keypoints=2, hidden_dim=8, **features)
    cfg = make_policy_config("film_cnn", state_rotation="matrix", **small)
    assert cfg.normalization_mapping["STATE"] == NormalizationMode.IDENTITY
    assert cfg.normalization_mapping["ACTION"] == NormalizationMode.MEAN_STD
    policy = get_policy_class("film_cnn")(cfg)
    assert policy.state.in_features == 10
    policy.save_pretrained(tmp_path / "matrix")
    loaded = load_config(tmp_path / "matrix")  # as checkpoints load
    assert loaded.state_rotation == "matrix"
    assert loaded.normalization_mapping["STATE"] == NormalizationMode.IDENTITY
    # a config saved before the field existed loads as the euler state it was trained on
    get_policy_class("film_cnn")(make_policy_config("film_cnn", **small)).save_pretrained(
        tmp_path / "old"
    )
    raw = json.loads((tmp_path / "old" / "config.json").read_text())
    raw.pop("state_rotation")
    (tmp_path / "old" / "config.json").write_text(json.dumps(raw))
    old = load_config(tmp_path / "old")
    assert old.state_rotation == "euler"
    assert old.normalization_mapping["STATE"] == NormalizationMode.MEAN_STD
    with pytest.raises(ValueError, match="state_rotation"):
        make_policy_config("film_cnn", state_rotation="quat", **small)
    bad = dict(small, input_features={**features["input_features"]})
    bad["input_features"]["observation.state"] = PolicyFeature(FeatureType.STATE, (6,))
    with pytest.raises(ValueError, match=r"\(7,\)"):
        get_policy_class("film_cnn")(make_policy_config("film_cnn", state_rotation="matrix", **bad))
