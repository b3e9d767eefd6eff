"""Config of the `film_cnn` policy (a LeRobot `PreTrainedConfig` subclass)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from lerobot.configs import NormalizationMode, PreTrainedConfig
from lerobot.optim import AdamWConfig
from lerobot.optim.schedulers import CosineDecayWithWarmupSchedulerConfig


@PreTrainedConfig.register_subclass("film_cnn")
@dataclass
class FilmCnnConfig(PreTrainedConfig):
    """Per camera a conv encoder whose layers are FiLM-modulated by the primitive label, read out as
    spatial-softmax keypoints; an MLP maps keypoints + state + label to an action chunk (L1 loss).

    The label is encoded from hashed words and word pairs, so any text has an embedding and a new
    primitive's label shares words ("gripper", "block") with the known ones.
    """

    n_obs_steps: int = 1
    chunk_size: int = 10
    n_action_steps: int = 5

    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "VISUAL": NormalizationMode.IDENTITY,
            "STATE": NormalizationMode.MEAN_STD,
            "ACTION": NormalizationMode.MEAN_STD,
        }
    )

    conv_channels: tuple[int, ...] = (32, 32, 32)  # first layer has stride 2, the others stride 1
    num_keypoints: int = 32
    keypoint_moments: bool = (
        False  # also read each keypoint's spread and orientation (see SpatialSoftmax)
    )
    label_buckets: int = 4096  # hashed word / word-pair vocabulary
    label_dim: int = 64
    state_dim: int = 64
    # How the state's orientation (roll, pitch, yaw, extrinsic xyz) reaches the network:
    # "euler": the three angles, normalized with the dataset's mean/std like the rest of the state;
    # "matrix": the first two columns of the rotation matrix (continuous, Zhou et al. 2019), the
    # position in decimetres and the gripper as they are (the state is then not normalized).
    # Why: a side grasp holds the gripper level, pitch -90 deg, where roll and yaw are degenerate:
    # a kept side approach's roll jumped between -85 and 190 deg from frame to frame once level,
    # and a tilt past upright reads like one short of it (e6d5761's learned pour tilt back ran
    # 45-62 deg past upright on 8 of 8 probed seeds).
    # The default stays "euler" so checkpoints trained before the field existed load as trained.
    state_rotation: Literal["euler", "matrix"] = "euler"
    # an "euler" state is clamped to +-N std: after a flip's rotation the gripper pitch is 90 deg,
    # ~150 std out in pick-and-place data, and unclamped the "lower gripper" it never saw that way
    # drifted 22 cm ("matrix" features are bounded by construction and not clamped)
    state_clip: float | None = 5.0
    hidden_dim: int = 256
    num_hidden: int = 2
    dropout: float = 0.0
    progress_index: int | None = (
        None  # action dim learned on padded chunk entries too (see policy.data)
    )
    shift_augment: int = 4  # random image shift of up to +-N pixels while training (0: off)

    optimizer_lr: float = 1e-3
    optimizer_weight_decay: float = 1e-4
    scheduler_warmup_steps: int = 200
    scheduler_decay_steps: int = 10000
    scheduler_decay_lr: float = 1e-5

    def __post_init__(self) -> None:
        super().__post_init__()
        self.conv_channels = tuple(self.conv_channels)
        if self.n_action_steps > self.chunk_size:
            raise ValueError(
                f"n_action_steps ({self.n_action_steps}) must be <= chunk_size ({self.chunk_size})"
            )
        if self.n_obs_steps != 1:
            raise ValueError(
                f"film_cnn takes one observation step, got n_obs_steps={self.n_obs_steps}"
            )
        if not self.conv_channels:
            raise ValueError("conv_channels must name at least one layer")
        if self.state_rotation not in ("euler", "matrix"):
            raise ValueError(
                f"state_rotation must be 'euler' or 'matrix', got {self.state_rotation!r}"
            )
        if self.state_rotation == "matrix":  # the model encodes the raw state itself
            self.normalization_mapping = {
                **self.normalization_mapping,
                "STATE": NormalizationMode.IDENTITY,
            }

    def get_optimizer_preset(self) -> AdamWConfig:
        return AdamWConfig(lr=self.optimizer_lr, weight_decay=self.optimizer_weight_decay)

    def get_scheduler_preset(self) -> CosineDecayWithWarmupSchedulerConfig:
        return CosineDecayWithWarmupSchedulerConfig(
            peak_lr=self.optimizer_lr,
            decay_lr=self.scheduler_decay_lr,
            num_warmup_steps=self.scheduler_warmup_steps,
            num_decay_steps=self.scheduler_decay_steps,
        )

    def validate_features(self) -> None:
        if not self.image_features:
            raise ValueError(
                "film_cnn needs at least one camera (observation.images.*) among the inputs"
            )
        if self.action_feature is None:
            raise ValueError("film_cnn needs an `action` output feature")
        state = self.robot_state_feature
        if self.state_rotation == "matrix" and state is not None and state.shape != (7,):
            raise ValueError(
                "state_rotation 'matrix' reads observation.state as x, y, z, roll, pitch, yaw, "
                f"gripper (7,), got shape {tuple(state.shape)}"
            )

    @property
    def observation_delta_indices(self) -> None:
        return None

    @property
    def action_delta_indices(self) -> list[int]:
        return list(range(self.chunk_size))

    @property
    def reward_delta_indices(self) -> None:
        return None
