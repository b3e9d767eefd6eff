"""Run primitives with a trained policy: act until progress, stall, a completion check or a
limit."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import torch
from lerobot.policies.factory import make_pre_post_processors
from pydantic import BaseModel

from insight.errors import RobotFault
from insight.policy import build
from insight.policy.data import ACTION_DIM, MotionEnvelope, resize_images
from insight.robots.base import Observation, RobotEnv
from insight.rotations import local_delta

EndReason = Literal[
    "progress",
    "stall",
    "gripper_settled",
    "travel_limit",
    "completion_check",
    "step_limit",
    "error",
]
#: a completion check gets (label, observation) and returns True once it votes the primitive done
CompletionCheck = Callable[[str, Observation], bool]


class PrimitiveOutcome(BaseModel):
    """Why and when a primitive ended (small; the trajectory stays in `Rollout`)."""

    label: str
    ended_by: EndReason
    steps: int
    final_progress: float
    error: str | None = None


@dataclass
class Rollout:
    outcome: PrimitiveOutcome
    states: np.ndarray  # (steps + 1, 7)
    actions: np.ndarray  # (steps, 7)
    progress: np.ndarray  # (steps,)
    observations: list[Observation] = field(default_factory=list)  # kept only when asked

    def save(self, path: Path) -> Path:
        np.savez_compressed(
            path,
            states=self.states,
            actions=self.actions,
            progress=self.progress,
            outcome=self.outcome.model_dump_json(),
        )
        return Path(path)


class LoadedPolicy:
    """A trained checkpoint behind `reset()` / `act(observation, label) -> (action7, progress)`."""

    def __init__(
        self, model_dir: Path, device: str = "cpu", n_action_steps: int | None = None
    ) -> None:
        self.policy, self.config = build.load_checkpoint_policy(
            model_dir, trainable=False, device=device
        )
        self.policy.eval()
        if n_action_steps is not None:  # how many actions of each chunk run before re-planning
            chunk = int(getattr(self.config, "chunk_size", 1))
            if not 1 <= n_action_steps <= chunk:
                raise ValueError(
                    f"n_action_steps must be in [1, {chunk}] (the chunk size), got {n_action_steps}"
                )
            self.config.n_action_steps = n_action_steps
            self.policy.reset()
        self.pre, self.post = make_pre_post_processors(
            self.config,
            pretrained_path=str(model_dir),
            preprocessor_overrides=build.processor_overrides(self.config, model_dir),
        )
        meta = model_dir.parent / _meta_name()
        info = json.loads(meta.read_text()) if meta.is_file() else {}
        self.vocabulary: list[str] = info.get("vocabulary", [])
        self.image_size: int | None = info.get("image_size")
        self.camera_keys = [
            k for k in self.config.input_features if k.startswith("observation.images.")
        ]
        self.n_action_steps = int(getattr(self.config, "n_action_steps", 1))

    def reset(self) -> None:
        self.policy.reset()

    @torch.no_grad()
    def act(self, obs: Observation, label: str) -> tuple[np.ndarray, float]:
        """One control step: the 7-D action for `obs` under prompt `label`, and predicted
        progress."""
        batch: dict = {
            "observation.state": torch.as_tensor(obs.state, dtype=torch.float32),
            "task": label,
        }
        for key in self.camera_keys:
            img = torch.from_numpy(np.ascontiguousarray(obs.images[key.rsplit(".", 1)[-1]]))
            img = img.permute(2, 0, 1).float() / 255.0
            batch[key] = resize_images(img, self.image_size)
        out = self.post(self.policy.select_action(self.pre(batch)))
        vec = out.reshape(-1).cpu().numpy().astype(np.float32)
        if vec.shape[0] != ACTION_DIM:
            raise ValueError(f"policy produced a {vec.shape[0]}-D action, expected {ACTION_DIM}")
        return vec[:7], float(vec[7])


def _meta_name() -> str:
    from insight.policy.training import META_FILE

    return META_FILE


def load_policy(
    checkpoint: str | Path, device: str = "cpu", n_action_steps: int | None = None
) -> LoadedPolicy:
    """Load a published checkpoint dir (or its `pretrained_model` dir) for execution;
    `n_action_steps` overrides the checkpoint's (actions run per predicted chunk)."""
    return LoadedPolicy(build.saved_model_dir(Path(checkpoint)), device, n_action_steps)


def run_primitive(
    policy: LoadedPolicy,
    env: RobotEnv,
    label: str,
    *,
    progress_threshold: float = 0.95,
    stall_speed: float = 1e-3,
    stall_rot: float = 5e-3,
    stall_steps: int = 10,
    gripper_travel: float | None = 0.1,
    gripper_rest: float = 5e-3,
    completion_check: CompletionCheck | None = None,
    confirm_progress: Callable[[Observation], bool] | None = None,
    max_steps: int = 200,
    keep_observations: bool = False,
    envelope: MotionEnvelope | None = None,
) -> Rollout:
    """Execute `label` on `env` from its current state until one of the end conditions fires.

    Ends on predicted progress >= `progress_threshold` (before running that step's action, which
    the policy places past the primitive's end); end-effector translation below
    `stall_speed` [m/step], rotation below `stall_rot` [rad/step] and an unchanged gripper for
    `stall_steps` consecutive steps (a rotation in place is motion: turning a held block upright
    moves no position);
    a gripper that moved more than `gripper_travel` (of its 0-1 closure) since the start and then
    changed less than `gripper_rest` a step for `stall_steps` steps, whatever the arm does (a
    close or an open is over once the fingers rest: a gripper primitive's ~10-frame episodes
    train progress to at most ~0.9, short of the threshold, and a learned open whose command
    hovers near 0.1 creeps the fingers past the stall's 1e-3 while the arm drifts, to the step
    limit; a gripping hand's fingers shift by a few hundredths at most; None: off; never inside
    an acquired gap's `envelope`, a single-axis arm motion whose fingers move only when contact
    squeezed them before it: a drawer push that began with fingers pressed half shut on the
    handle ended once they had sprung open, short of closing the drawer);
    `completion_check(label, obs)` returning True (e.g. a VLM voter); or `max_steps`. With
    `confirm_progress`, learned progress at the threshold ends the primitive only if
    `confirm_progress(obs)` agrees; otherwise that step runs and the primitive goes on (an OOD
    approach whose progress head reads "done" short of the object). `envelope` (an acquired
    gap's, from its training data) zeroes the action's other motion dims, so the gap runs on the
    axis it was learned on, and ends it once it has gone as far along that axis as its
    training episodes reached ("travel_limit"): past that the policy extrapolates (a learned
    pour tilt whose episodes turned 100-165 deg asked for 263-276 on 6 of 8 seeds).
    """
    policy.reset()
    obs = env.observe()
    states, actions, progress, kept = [obs.state.copy()], [], [], [obs] if keep_observations else []
    ended: EndReason = "step_limit"
    error, still, rested, last_prog = None, 0, 0, 0.0
    along = np.zeros(6)  # summed motion (m, rad) inside an envelope
    try:
        for _ in range(max_steps):
            action, prog = policy.act(obs, label)
            if envelope is not None:
                action = envelope.clip(action, along)
            last_prog = prog
            if prog >= progress_threshold and (confirm_progress is None or confirm_progress(obs)):
                ended = "progress"  # this step is past the primitive's end: do not run it
                break
            obs = env.step(action).observation
            along += action[:6]
            actions.append(action)
            progress.append(prog)
            states.append(obs.state.copy())
            if keep_observations:
                kept.append(obs)
            moved = np.linalg.norm(states[-1][:3] - states[-2][:3])
            turned = np.linalg.norm(local_delta(states[-2][3:6], states[-1][3:6]))
            gripper_still = abs(states[-1][6] - states[-2][6]) < 1e-3
            still = still + 1 if moved < stall_speed and turned < stall_rot and gripper_still else 0
            if still >= stall_steps:
                ended = "stall"
                break
            travelled = (
                gripper_travel is not None
                and envelope is None
                and abs(states[-1][6] - states[0][6]) > gripper_travel
            )
            resting = abs(states[-1][6] - states[-2][6]) < gripper_rest
            rested = rested + 1 if travelled and resting else 0
            if rested >= stall_steps:
                ended = "gripper_settled"
                break
            if envelope is not None and envelope.reached(along):
                ended = "travel_limit"
                break
            if completion_check is not None and completion_check(label, obs):
                ended = "completion_check"
                break
    except RobotFault:  # the robot stopped: not this primitive's outcome, the run's end
        raise
    except Exception as e:  # noqa: BLE001 - a failed primitive is an outcome, not a crash
        ended, error = "error", f"{type(e).__name__}: {e}"
    outcome = PrimitiveOutcome(
        label=label, ended_by=ended, steps=len(actions), final_progress=last_prog, error=error
    )
    return Rollout(
        outcome,
        np.asarray(states, np.float32),
        np.asarray(actions, np.float32).reshape(-1, 7),
        np.asarray(progress, np.float32),
        kept,
    )
