"""In-memory record of one primitive execution: what becomes a training episode if accepted."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from insight.robots.base import Observation


@dataclass
class PrimitiveEpisode:
    """Frames of one primitive: observation before each action, the action, and progress."""

    label: str
    known: bool = False  # a known primitive's run kept for its label (`keeps_checked`), not a gap
    states: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    images: dict[str, list[np.ndarray]] = field(default_factory=dict)

    def add(self, obs: Observation, action: np.ndarray) -> None:
        self.states.append(np.asarray(obs.state, dtype=np.float32).copy())
        self.actions.append(np.asarray(action, dtype=np.float32).copy())
        for name, img in obs.images.items():
            self.images.setdefault(name, []).append(img.copy())

    @classmethod
    def of_rollout(cls, label: str, observations: list[Observation], actions) -> PrimitiveEpisode:
        """A policy rollout's frames (its observations before each action) as a known episode."""
        ep = cls(label=label, known=True)
        for obs, action in zip(observations, actions, strict=False):
            ep.add(obs, action)
        return ep

    def __len__(self) -> int:
        return len(self.actions)

    @property
    def progress(self) -> np.ndarray:
        """Normalized time within the primitive, in [0, 1) as in the segmented base data."""
        n = len(self)
        return (np.arange(n, dtype=np.float32) / max(n, 1)).reshape(-1, 1)
