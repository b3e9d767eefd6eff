"""Every deployment's run form describes its parameters; `insight flywheel` checks its inputs, and
a missing base, in one line before any Prefect server starts."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from insight.cli.main import app


def test_every_deployment_parameter_has_a_description():
    from insight.flows.deployments import build_deployments

    deployments = {f"{d.flow_name}/{d.name}": d for d in build_deployments(skip_missing=False)}
    assert (
        "bootstrap/flip" in deployments and "bootstrap/pour" not in deployments
    )  # pour builds on twist
    for name, d in deployments.items():
        props = d._parameter_openapi_schema.properties
        assert props, name
        undescribed = [k for k, v in props.items() if not v.get("description")]
        assert not undescribed, f"{name}: {undescribed}"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["flywheel", "nope"], "unknown skill preset 'nope'"),
        (["flywheel", "flip", "--runner", "nope"], "unknown runner preset 'nope'"),
        (["flywheel", "flip", "--vlm", "nope"], "nope"),
        (["flywheel", "flip"], "'pick_place-primitives-policy', which is not in store"),
        (["flywheel", "pour"], "run the 'flywheel/twist' deployment"),
    ],
)
def test_flywheel_inputs_fail_in_one_line_before_prefect(tmp_store, monkeypatch, args, needle):
    monkeypatch.setenv(
        "PREFECT_API_URL", "http://127.0.0.1:9/api"
    )  # nothing listens: no flow may start
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 2, r.output
    assert (
        r.output.startswith("error: ")
        and needle in r.output
        and len(r.output.strip().splitlines()) == 1
    )
    if args == ["flywheel", "flip"]:
        assert (
            "run the 'bootstrap/flip' deployment (insight up) or `insight demo --skill flip`"
            in r.output
        )
