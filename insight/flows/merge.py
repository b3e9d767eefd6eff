"""Prefect flow `merge`: acquired primitive datasets into a base one, as a cached task."""

from __future__ import annotations

from prefect import flow, task
from prefect.cache_policies import INPUTS, TASK_SOURCE

from insight.acquisition.merge import merge_into
from insight.orchestration.artifacts import publish_lineage_artifact
from insight.orchestration.options import task_options
from insight.orchestration.runs import current_flow_run_id
from insight.storage import open_store
from insight.storage.hashing import cache_version


@task(name="merge-datasets")
def merge_task(base: str, acquired: list[str], out: str, store_root: str, version: str) -> str:
    st = open_store(store_root, flow_run_id=current_flow_run_id())
    ref = merge_into(st, base, acquired, out)
    publish_lineage_artifact(st.lineage(ref))
    return str(ref)


@flow(name="merge", log_prints=True)
def merge(base: str, acquired: list[str], out: str, store: str | None = None) -> str:
    """Merge acquired primitive datasets into a base primitive dataset as a new version of `out`.

    Args:
        base: Base primitive dataset, NAME[@vN].
        acquired: Acquired primitive datasets, NAME[@vN] each.
        out: Name of the merged dataset to publish.
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
    """
    st = open_store(store, flow_run_id=current_flow_run_id())
    refs = [str(st.resolve(r)) for r in (base, *acquired)]  # pin versions: they key the cache
    return merge_task.with_options(
        **task_options(st.root, cache_policy=(INPUTS - "store_root") + TASK_SOURCE)
    )(base=refs[0], acquired=refs[1:], out=out, store_root=str(st.root), version=cache_version())
