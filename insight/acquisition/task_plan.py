"""Run a sim task's scripted plan with a trained policy, through the trial executor.

The same executor as trials and evaluation (`run_trial` with a given plan, no gaps, no oracle),
acquired gaps inside their envelopes as a skill runs them, so `insight run-plan` and the
pick-and-place benchmark measure what the flywheel does short of its VLM (no completion checks:
learned termination alone); optionally recorded to a rerun file (cameras, end-effector,
predicted progress, boundaries).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from insight.acquisition.runtime import PolicyRunner
from insight.acquisition.trial import TrialResult, run_trial
from insight.schemas import HOME_STEP, Plan


def run_task_plan(
    known: PolicyRunner,
    task: str,
    *,
    seed: int = 0,
    record: Path | None = None,
    robot: str = "sim",
) -> TrialResult:
    """Reset `task`'s scene at `seed`, run every plan label on `known`, return home; scored by the
    sim. `known` runs acquired gaps within its envelopes as trials do (`checkpoint_runner`).
    `robot`: a sim `robot.type` (`sim` = `sim-gripper`, or `sim-panda`)."""
    from insight.robots.config import sim_robot
    from insight.sim.tasks.registry import load_task_spec, make_env

    kind = sim_robot(robot)
    spec = load_task_spec(task)
    size = known.policy.image_size or 64
    env = make_env(task, width=size, height=size, robot=kind)
    rec = _Recorder(record) if record else None
    try:
        if rec:
            known = replace(known, on_rollout=rec.rollout)
        labels = spec.labels()  # a HOME_STEP among them is the robot's routine, not the policy's
        result = run_trial(
            env,
            None,
            known,
            instruction=spec.instruction,
            vocabulary=set(labels) - {HOME_STEP},
            seed=seed,
            plan=Plan(primitive_sequence=labels),
            allow_gaps=False,
            judge=False,
            release_at_home=spec.release_at_home,
        ).result
    finally:
        env.close()
    if rec:
        rec.close(result)
    return result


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

    def rollout(self, roll) -> None:
        if self.step == 0 and roll.observations:
            self.frame(roll.observations[0], 0.0)
        o = roll.outcome
        for obs, prog in zip(roll.observations[1:], roll.progress, strict=False):
            self.frame(obs, float(prog))
        self.rr.log(
            "plan", self.rr.TextLog(f"{o.label}: ended by {o.ended_by} after {o.steps} steps")
        )

    def close(self, result: TrialResult) -> None:
        self.rr.log(
            "plan",
            self.rr.TextLog(
                f"task success: {result.truth_success}"
                + (f" ({result.error})" if result.error else "")
            ),
        )
        self.rr.disconnect()
