"""Deployment schedules: a skill preset's `schedule:` and what `insight up` keeps across restarts.

```yaml
schedule: {cron: "0 3 * * *", timezone: Europe/Berlin}   # or {interval: 3600} (seconds)
schedule: {interval: PT6H, active: false}                 # created paused
```

`prefect.serve` re-applies every deployment on start, which replaces its schedules with the
code's and unpauses it. `keep_user_state` turns that into: schedules and the pause flag set in
the UI or with `prefect deployment schedule ...` stay; the preset's schedule (slug
`skill-preset: <when>`, which the UI shows as its name) is written only when it is new or its
timing changed, and removed with it.
"""

from __future__ import annotations

from datetime import timedelta
from zoneinfo import ZoneInfo, ZoneInfoNotFoundError

from prefect import get_client
from prefect._internal.schemas.validators import validate_cron_string
from prefect.client.schemas.actions import DeploymentScheduleCreate
from prefect.exceptions import ObjectNotFound
from prefect.schedules import Schedule
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from insight.config import PresetError, load_preset

PRESET_SLUG = "skill-preset"


def is_preset(slug: str | None) -> bool:
    """The preset's schedule: `skill-preset: <when>` (plain `skill-preset` as written before)."""
    return slug is not None and (slug == PRESET_SLUG or slug.startswith(f"{PRESET_SLUG}: "))


class ScheduleConfig(BaseModel):
    """When a skill's `flywheel/<skill>` deployment runs on its own."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    cron: str | None = Field(None, description="cron expression, e.g. '0 3 * * *'")
    interval: timedelta | None = Field(None, description="seconds or an ISO 8601 duration (PT6H)")
    timezone: str | None = Field(None, description="IANA name for cron times (default UTC)")
    active: bool = Field(True, description="false: the schedule is created paused")

    @field_validator("timezone")
    @classmethod
    def _known_zone(cls, v: str | None) -> str | None:
        if v is not None:
            try:
                ZoneInfo(v)
            except (ZoneInfoNotFoundError, ValueError):
                raise ValueError(
                    f"unknown timezone {v!r} (an IANA name such as Europe/Berlin)"
                ) from None
        return v

    @model_validator(mode="after")
    def _one_kind(self) -> ScheduleConfig:
        if (self.cron is None) == (self.interval is None):
            raise ValueError("give exactly one of cron or interval")
        if self.interval is not None and self.interval <= timedelta(0):
            raise ValueError(f"interval must be positive, got {self.interval}")
        if self.cron is not None:
            validate_cron_string(self.cron)
        return self

    @property
    def label(self) -> str:
        """The slug, which the UI shows as its name: `skill-preset: cron 0 3 * * * (UTC)`."""
        if self.cron is not None:
            when = f"cron {self.cron} ({self.timezone or 'UTC'})"
        else:
            assert self.interval is not None  # one of the two, by validation
            s = int(self.interval.total_seconds())
            when = f"every {s // 3600} h" if s % 3600 == 0 else f"every {s} s"
        return f"{PRESET_SLUG}: {when}"

    def to_prefect(self):
        """The `prefect.schedules.Schedule` for `to_deployment(schedule=...)`."""
        return Schedule(
            cron=self.cron,
            interval=self.interval,
            timezone=self.timezone,
            active=self.active,
            slug=self.label,
        )


def skill_schedule(skill: str) -> ScheduleConfig | None:
    """The preset's `schedule:` (None when it has none); a bad one is a one-line PresetError."""
    raw = load_preset("skills", skill).get("schedule")
    if raw is None:
        return None
    try:
        return ScheduleConfig.model_validate(raw)
    except ValidationError as e:
        err = e.errors()[0]
        where = ".".join(["schedule", *(str(x) for x in err["loc"])])
        raise PresetError(
            f"skill {skill!r}: {where}: {err['msg'].removeprefix('Value error, ')}"
        ) from None


def _timing(schedule) -> dict:
    return schedule.model_dump(mode="json", exclude={"anchor_date"})


def keep_user_state(deployments: list) -> None:
    """Adjust RunnerDeployments before `serve` so re-applying keeps what the server already holds
    (its schedules are re-sent as they are: the update API has no "leave them")."""
    with get_client(sync_client=True) as client:
        for d in deployments:
            try:
                old = client.read_deployment_by_name(f"{d.flow_name}/{d.name}")
            except ObjectNotFound:
                continue  # created as the code says
            d.paused = old.paused
            preset = next((s for s in d.schedules or [] if is_preset(s.slug)), None)
            current = next((s for s in old.schedules if is_preset(s.slug)), None)
            if preset is None and current is not None:  # dropped from the preset
                client.delete_deployment_schedule(old.id, current.id)
            unchanged = (
                preset is not None
                and current is not None
                and _timing(current.schedule) == _timing(preset.schedule)
            )  # then the server's is kept: its active flag may have been toggled
            kept = [s for s in old.schedules if not is_preset(s.slug) or unchanged]
            d.schedules = ([] if unchanged or preset is None else [preset]) + [
                DeploymentScheduleCreate(
                    schedule=s.schedule,
                    active=s.active,
                    parameters=s.parameters,
                    max_scheduled_runs=s.max_scheduled_runs,
                    slug=s.slug,
                )
                for s in kept
            ]
