"""The `film_cnn` policy: label-conditioned (FiLM) conv encoders with spatial-softmax keypoints.

Why this shape for a CPU: a vision transformer trained from scratch on 64x64 frames steers toward
the block but stops centimetres short; spatial-softmax keypoints (robomimic, diffusion policy)
read object positions to sub-pixel precision from a few thousand small conv steps, and FiLM lets
the label choose what the features attend to ("the block" vs "the target").
"""

from __future__ import annotations

import re
import zlib
from collections import deque

import torch
import torch.nn.functional as F
from lerobot.policies import PreTrainedPolicy
from lerobot.utils.constants import ACTION, OBS_STATE
from torch import Tensor, nn

from insight.policy.film_cnn.configuration_film_cnn import FilmCnnConfig


def label_tokens(text: str, buckets: int) -> list[int]:
    """Hashed ids of the label's words and adjacent word pairs (crc32: stable across processes)."""
    words = re.findall(r"[a-z0-9]+", text.lower())
    grams = words + [f"{a} {b}" for a, b in zip(words, words[1:], strict=False)]
    return [zlib.crc32(g.encode()) % buckets for g in grams] or [0]


class LabelEncoder(nn.Module):
    def __init__(self, buckets: int, dim: int) -> None:
        super().__init__()
        self.buckets = buckets
        self.embed = nn.EmbeddingBag(buckets, dim, mode="mean")
        self.mlp = nn.Sequential(nn.Linear(dim, dim), nn.ReLU(), nn.Linear(dim, dim))
        self._ids: dict[str, list[int]] = {}

    def forward(self, labels: list[str]) -> Tensor:
        ids: list[int] = []
        offsets: list[int] = []
        for text in labels:
            if text not in self._ids:
                self._ids[text] = label_tokens(text, self.buckets)
            offsets.append(len(ids))
            ids.extend(self._ids[text])
        device = self.embed.weight.device
        emb = self.embed(torch.tensor(ids, device=device), torch.tensor(offsets, device=device))
        return self.mlp(emb)


def state_features(state: Tensor) -> Tensor:
    """(B, 7) x, y, z [m], roll, pitch, yaw [rad, extrinsic xyz: R = Rz Ry Rx], gripper ->
    (B, 10): the position in decimetres, R's first two columns, the gripper. Unlike the angles,
    R is the same for every (roll, yaw) pair that names one orientation at pitch +-90 deg."""
    (cr, cp, cy), (sr, sp, sy) = state[:, 3:6].cos().unbind(-1), state[:, 3:6].sin().unbind(-1)
    first = torch.stack([cy * cp, sy * cp, -sp], dim=-1)
    second = torch.stack([cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr], dim=-1)
    return torch.cat([state[:, :3] * 10.0, first, second, state[:, 6:7]], dim=-1)


class SpatialSoftmax(nn.Module):
    """(B, K, H, W) feature maps -> per map the expected (x, y) in [-1, 1]: (B, 2K).

    With `moments`, also each attention's shape: spread sqrt(var_x + var_y) and orientation
    ((var_x - var_y), 2 cov_xy) / (var_x + var_y), (B, 5K). Why: a mean says where the block is, not
    which way it lies; the orientation pair is the double angle (cos 2t, sin 2t) scaled by
    elongation, so it is continuous and symmetric under a half turn, exactly like a parallel-jaw
    grasp's yaw.
    """

    def __init__(self, moments: bool = False) -> None:
        super().__init__()
        self.moments = moments
        self.log_temperature = nn.Parameter(torch.zeros(()))

    def forward(self, x: Tensor) -> Tensor:
        b, k, h, w = x.shape
        attn = torch.softmax(x.reshape(b, k, h * w) / self.log_temperature.exp(), dim=-1)
        ys = torch.linspace(-1.0, 1.0, h, device=x.device, dtype=x.dtype)
        xs = torch.linspace(-1.0, 1.0, w, device=x.device, dtype=x.dtype)
        grid_y, grid_x = (g.reshape(-1, 1) for g in torch.meshgrid(ys, xs, indexing="ij"))
        ex, ey = attn @ grid_x, attn @ grid_y
        if not self.moments:
            return torch.cat([ex, ey], dim=-1).reshape(b, 2 * k)
        vx = (attn @ grid_x.square() - ex.square()).clamp(min=0.0)
        vy = (attn @ grid_y.square() - ey.square()).clamp(min=0.0)
        cxy = attn @ (grid_x * grid_y) - ex * ey
        total = vx + vy + 1e-6
        return torch.cat(
            [ex, ey, total.sqrt(), (vx - vy) / total, 2.0 * cxy / total], dim=-1
        ).reshape(b, 5 * k)


class FilmEncoder(nn.Module):
    """One camera: conv layers (the first with stride 2), each FiLM-modulated by the label."""

    def __init__(
        self, channels: tuple[int, ...], num_keypoints: int, label_dim: int, moments: bool = False
    ) -> None:
        super().__init__()
        self.convs, self.norms, self.films = nn.ModuleList(), nn.ModuleList(), nn.ModuleList()
        c_in = 3
        for i, c in enumerate(channels):
            self.convs.append(nn.Conv2d(c_in, c, 3, stride=2 if i == 0 else 1, padding=1))
            self.norms.append(nn.GroupNorm(min(8, c), c, affine=False))
            film = nn.Linear(label_dim, 2 * c)
            nn.init.zeros_(film.weight)  # start as plain conv layers: gamma = 1, beta = 0
            nn.init.zeros_(film.bias)
            self.films.append(film)
            c_in = c
        self.keypoints = nn.Conv2d(c_in, num_keypoints, 1)
        self.softmax = SpatialSoftmax(moments)
        self.out_dim = (5 if moments else 2) * num_keypoints + c_in

    def forward(self, img: Tensor, label: Tensor) -> Tensor:
        x = img * 2.0 - 1.0
        for conv, norm, film in zip(self.convs, self.norms, self.films, strict=True):
            gamma, beta = film(label).chunk(2, dim=-1)
            x = F.relu(norm(conv(x)) * (1.0 + gamma[..., None, None]) + beta[..., None, None])
        return torch.cat([self.softmax(self.keypoints(x)), x.mean(dim=(-2, -1))], dim=-1)


def random_shift(img: Tensor, pad: int) -> Tensor:
    """Shift each image by a random whole number of pixels in [-pad, pad] (edges replicated)."""
    b, _, h, w = img.shape
    padded = F.pad(img, (pad, pad, pad, pad), mode="replicate")
    dx = torch.randint(0, 2 * pad + 1, (b,), device=img.device)
    dy = torch.randint(0, 2 * pad + 1, (b,), device=img.device)
    rows = dy[:, None] + torch.arange(h, device=img.device)[None]  # (b, h)
    cols = dx[:, None] + torch.arange(w, device=img.device)[None]  # (b, w)
    idx = (rows[:, :, None] * (w + 2 * pad) + cols[:, None, :]).reshape(b, 1, h * w)
    flat = padded.reshape(b, img.shape[1], -1)
    return flat.gather(2, idx.expand(-1, img.shape[1], -1)).reshape(b, img.shape[1], h, w)


class FilmCnnPolicy(PreTrainedPolicy):
    config_class = FilmCnnConfig
    name = "film_cnn"

    def __init__(self, config: FilmCnnConfig, **kwargs) -> None:
        super().__init__(config)
        config.validate_features()
        self.config = config
        self.camera_keys = sorted(config.image_features)
        self.label = LabelEncoder(config.label_buckets, config.label_dim)
        self.encoders = nn.ModuleList(
            FilmEncoder(
                config.conv_channels,
                config.num_keypoints,
                config.label_dim,
                config.keypoint_moments,
            )
            for _ in self.camera_keys
        )
        state = config.robot_state_feature
        self.state = None
        if state is not None:
            width_in = 10 if config.state_rotation == "matrix" else state.shape[0]
            self.state = nn.Linear(width_in, config.state_dim)
        # nn.ModuleList yields `Module` (attributes typed Tensor | Module): these are FilmEncoders
        width = sum(e.out_dim for e in self.encoders) + config.label_dim  # type: ignore[misc]
        width += config.state_dim if self.state is not None else 0
        self.action_dim = config.action_feature.shape[0]
        layers: list[nn.Module] = []
        for _ in range(config.num_hidden):
            layers += [nn.Linear(width, config.hidden_dim), nn.ReLU(), nn.Dropout(config.dropout)]
            width = config.hidden_dim
        layers.append(nn.Linear(width, config.chunk_size * self.action_dim))
        self.head = nn.Sequential(*layers)
        self.reset()

    def get_optim_params(self):
        return self.parameters()

    def reset(self) -> None:
        self._queue: deque[Tensor] = deque(maxlen=self.config.n_action_steps)

    def _chunk(self, batch: dict) -> Tensor:
        labels = batch["task"]
        labels = [labels] if isinstance(labels, str) else list(labels)
        label = self.label(labels)
        feats = [label]
        for key, encoder in zip(self.camera_keys, self.encoders, strict=True):
            img = batch[key]
            if self.training and self.config.shift_augment > 0:
                img = random_shift(img, self.config.shift_augment)
            feats.append(encoder(img, label))
        if self.state is not None:
            state = batch[OBS_STATE]
            if self.config.state_rotation == "matrix":
                state = state_features(state)
            elif self.config.state_clip is not None:
                state = state.clamp(-self.config.state_clip, self.config.state_clip)
            feats.append(F.relu(self.state(state)))
        out = self.head(torch.cat(feats, dim=-1))
        return out.reshape(-1, self.config.chunk_size, self.action_dim)

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict, **kwargs) -> Tensor:
        self.eval()
        return self._chunk(batch)

    @torch.no_grad()
    def select_action(self, batch: dict, **kwargs) -> Tensor:
        self.eval()
        if not self._queue:
            chunk = self._chunk(batch)[:, : self.config.n_action_steps]
            self._queue.extend(chunk.transpose(0, 1))
        return self._queue.popleft()

    def forward(self, batch: dict) -> tuple[Tensor, dict]:
        pred = self._chunk(batch)
        err = (pred - batch[ACTION]).abs()  # (B, chunk, action_dim)
        pad = batch.get(f"{ACTION}_is_pad")
        keep = torch.ones_like(err[..., 0]) if pad is None else (~pad).to(err.dtype)
        keep = keep[..., None].expand_as(err).clone()
        if self.config.progress_index is not None:  # progress is defined past the segment end (1.0)
            keep[..., self.config.progress_index] = 1.0
        loss = (err * keep).sum() / keep.sum().clamp(min=1.0)
        return loss, {"l1": float(loss.detach())}
