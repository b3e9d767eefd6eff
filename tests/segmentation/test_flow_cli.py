"""The Prefect flow `segment` (cached per episode) and `insight segment`, on the sim task's
labels."""

import numpy as np
import pytest
from typer.testing import CliRunner

from tests.segmentation.factory import (
    SIM_LABELS,
    SIM_PICK_PLACE,
    pick_place_phases,
    publish_demos,
    relabel,
    synth_demo,
)


@pytest.fixture(scope="module")
def sim_store(tmp_path_factory):
    from insight.storage import open_store

    store = open_store(tmp_path_factory.mktemp("store"))
    rng = np.random.default_rng(4)
    demos = [synth_demo(relabel(pick_place_phases(rng), SIM_LABELS), rng) for _ in range(2)]
    return store, publish_demos(store, "demos", demos, SIM_PICK_PLACE), demos


def _task_states(flow_run_id):
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import FlowRunFilter, FlowRunFilterId

    with get_client(sync_client=True) as client:
        runs = client.read_task_runs(
            flow_run_filter=FlowRunFilter(id=FlowRunFilterId(any_=[flow_run_id]))
        )
    return sorted(r.state.name for r in runs if r.name.startswith("segment episode"))


def test_flow_segments_publishes_and_caches_per_episode(prefect_harness, sim_store):
    from insight.flows.segment import segment

    store, src, demos = sim_store
    first = segment(str(src), "prims", store=str(store.root), return_state=True)
    ref = first.result()
    rec = store.lineage(ref)
    assert rec.parents == [src] and rec.flow_run_id == str(first.state_details.flow_run_id)
    assert rec.num_episodes == sum(len(d.truth) for d in demos)
    assert _task_states(first.state_details.flow_run_id) == ["Completed", "Completed"]
    again = segment(str(src), "prims", store=str(store.root), return_state=True)
    assert again.result() == "prims@v2"
    assert _task_states(again.state_details.flow_run_id) == ["Cached", "Cached"]
    assert store.lineage("prims@v2").content_hash == rec.content_hash


def test_cli_segments_as_a_flow_or_in_process_and_reports_errors_in_one_line(
    prefect_harness, sim_store
):
    from insight.cli.main import app

    store, src, demos = sim_store
    runner = CliRunner()
    for name, opt in (("cli-prims", []), ("cli-prims-local", ["--no-prefect"])):
        ok = runner.invoke(
            app,
            ["segment", str(src), "--out", name, "--keep-whole", "--store", str(store.root), *opt],
        )
        assert ok.exit_code == 0, ok.output
        assert "0 per-demo VLM calls" in ok.output
        rec = store.lineage(name)
        assert rec.extra["whole_episodes"] == 2 and rec.extra["segments"] == sum(
            len(d.truth) for d in demos
        )
        assert (rec.flow_run_id is None) == bool(opt)  # the default runs as the flow `segment`
    bad = runner.invoke(app, ["segment", "nope", "--out", "x", "--store", str(store.root)])
    assert bad.exit_code == 2 and bad.output.strip().startswith("error: unknown dataset 'nope'")
    bad = runner.invoke(
        app, ["segment", str(src), "--out", "x", "--method", "dtw", "--store", str(store.root)]
    )
    assert bad.exit_code == 2 and "unknown method 'dtw'" in bad.output
