"""The project's deployments: one per flywheel skill plus each stage flow on its own.

`insight up` serves these; `prefect deployment run 'flywheel/flip'` then starts a run, and a skill
preset's `schedule:` (insight.flows.schedules) becomes its `flywheel/<skill>` deployment's schedule.
Stage flows are imported lazily so a stage that fails to import names itself in the error.
"""

from __future__ import annotations

import importlib
import logging
from dataclasses import dataclass, field

from prefect import Flow

from insight.acquisition.skill import load_skill
from insight.config import list_presets
from insight.flows.schedules import ScheduleConfig, skill_schedule


@dataclass(frozen=True)
class DeploymentSpec:
    flow: str  # "module:flow-name" (the @flow(name=...) defined in that module)
    name: str
    parameters: dict = field(default_factory=dict)
    description: str = ""
    schedule: ScheduleConfig | None = None


def _flywheel_skills() -> list[str]:
    return list_presets("skills")


def deployment_specs() -> list[DeploymentSpec]:
    specs = [
        DeploymentSpec(
            "insight.flows.ingest:ingest", "default", description="MCAP files -> dataset version"
        ),
        DeploymentSpec(
            "insight.flows.segment:segment", "default", description="demos -> primitive episodes"
        ),
        DeploymentSpec(
            "insight.flows.train:train", "default", description="train a steerable policy"
        ),
    ]
    for skill in _flywheel_skills():
        specs.append(
            DeploymentSpec(
                "insight.flows.flywheel:flywheel",
                skill,
                {"skill": skill},
                f"acquire, merge, retrain and evaluate the {skill} skill",
                skill_schedule(skill),
            )
        )
        if load_skill(skill).base_dataset_name.endswith(
            "-primitives"
        ):  # else another skill's output
            specs.append(
                DeploymentSpec(
                    "insight.flows.bootstrap:bootstrap",
                    skill,
                    {"skill": skill},
                    f"build the {skill} skill's base policy from scripted demos",
                )
            )
    specs.append(
        DeploymentSpec(
            "insight.flows.demo:demo",
            "quick",
            {"quick": True},
            "the flip flywheel from the shipped base at smoke size (insight demo --quick)",
        )
    )
    for stage in ("acquire", "merge", "evaluate"):
        specs.append(
            DeploymentSpec(
                f"insight.flows.{stage}:{stage}",
                "default",
                description=f"flywheel stage '{stage}' on its own",
            )
        )
    return specs


def load_flow(ref: str):
    """The Prefect flow named `name` in `module` (by flow name, not attribute name)."""
    module, name = ref.split(":")
    try:
        mod = importlib.import_module(module)
    except ImportError as e:
        raise RuntimeError(f"deployment flow {ref} cannot be loaded: {e}") from e
    for obj in vars(mod).values():
        if isinstance(obj, Flow) and obj.name == name:
            return obj
    raise RuntimeError(f"deployment flow {ref}: module {module} defines no flow named {name!r}")


def build_deployments(skip_missing: bool = True) -> list:
    """RunnerDeployments for `prefect.serve`; flows that do not import are skipped (and listed)."""
    out, missing = [], []
    for spec in deployment_specs():
        try:
            fl = load_flow(spec.flow)
        except RuntimeError as e:
            if not skip_missing:
                raise
            missing.append(str(e))
            continue
        out.append(
            fl.to_deployment(
                name=spec.name,
                parameters=spec.parameters,
                description=spec.description,
                schedule=spec.schedule.to_prefect() if spec.schedule else None,
                tags=["insight"],
            )
        )
    for m in missing:
        logging.getLogger(__name__).warning(m)
    return out
