"""Execute a task's primitive plan with a trained policy on the sim, optionally recorded to rerun."""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel

from insight.policy.runner import LoadedPolicy, PrimitiveOutcome, Rollout, run_primitive
from insight.robots.base import RobotEnv


class PrimitiveResult(PrimitiveOutcome):
    done: bool | None = None  # the sim's privileged check after the primitive (scoring only)


class PlanResult(BaseModel):
    task: str
    seed: int
    primitives: list[PrimitiveResult]
    success: bool | None  # None when the env cannot score itself


def execute_plan(
    policy: LoadedPolicy,
    task: str,
    *,
    seed: int = 0,
    max_steps: int = 200,
    record: Path | None = None,
    env: RobotEnv | None = None,
    labels: list[str] | None = None,
    **run_kwargs,
) -> PlanResult:
    """Reset the task's sim scene at `seed` and run each plan label in turn (all of them)."""
    from insight.sim.tasks.registry import load_task_spec, make_env

    own = env is None
    if env is None:
        size = policy.image_size or 64
        env = make_env(task, width=size, height=size)
    labels = labels or load_task_spec(task).labels()
    rec = _Recorder(record) if record else None
    try:
        obs = env.reset(seed)
        if rec:
            rec.frame(obs, 0.0)
        results = []
        for label in labels:
            roll = run_primitive(policy, env, label, max_steps=max_steps, keep_observations=rec is not None,
                                 **run_kwargs)
            done = env.is_primitive_done(label) if hasattr(env, "is_primitive_done") else None
            results.append(PrimitiveResult(**roll.outcome.model_dump(), done=done))
            if rec:
                rec.rollout(roll)
        success = env.is_success() if hasattr(env, "is_success") else None
    finally:
        if own:
            env.close()
    if rec:
        rec.close(success)
    return PlanResult(task=task, seed=seed, primitives=results, success=success)


class _Recorder:
    """Cameras, EE state, predicted progress and primitive boundaries in a rerun .rrd file."""

    def __init__(self, path: Path) -> None:
        import rerun as rr

        self.rr, self.step = rr, 0
        rr.init("insight-run-plan", spawn=False)
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        rr.save(str(path))

    def frame(self, obs, progress: float) -> None:
        rr = self.rr
        rr.set_time("step", sequence=self.step)
        for cam, img in obs.images.items():
            rr.log(f"camera/{cam}", rr.Image(img))
        rr.log("ee/position", rr.Points3D([obs.state[:3]]))
        rr.log("ee/gripper", rr.Scalars(float(obs.state[6])))
        rr.log("policy/progress", rr.Scalars(progress))
        self.step += 1

    def rollout(self, roll: Rollout) -> None:
        o = roll.outcome
        for obs, prog in zip(roll.observations[1:], roll.progress):
            self.frame(obs, float(prog))
        self.rr.log("plan", self.rr.TextLog(f"{o.label}: ended by {o.ended_by} after {o.steps} steps"))

    def close(self, success: bool | None) -> None:
        self.rr.log("plan", self.rr.TextLog(f"task success: {success}"))
        self.rr.disconnect()
