"""Base + acquired primitive datasets -> one training dataset (LeRobot's merge, stats recomputed,
labels linted), published as a new store version."""

from __future__ import annotations

from lerobot.datasets.dataset_tools import merge_datasets, recompute_stats
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from insight.schemas import DatasetRef
from insight.segmentation.config import load_config
from insight.segmentation.lint import lint_labels
from insight.storage import Store


def merge_into(st: Store, base: str, acquired: list[str], out: str) -> DatasetRef:
    """LeRobot merge of base + acquired datasets, stats recomputed, labels linted."""
    refs = [st.resolve(base), *(st.resolve(a) for a in acquired)]
    sources = [st.open_dataset(r) for r in refs]
    with st.publish(
        out, stage="merge", parents=refs, config={"merge": [str(r) for r in refs]}
    ) as pub:
        pub.path.rmdir()  # LeRobot creates its root itself
        merge_datasets(sources, output_repo_id=f"insight/{out}", output_dir=pub.path)
        merged = LeRobotDataset(repo_id=f"insight/{out}", root=pub.path)
        recompute_stats(merged)
        labels = sorted(set(merged.meta.tasks.index))
        findings = lint_labels(labels, load_config().lint)
        pub.extra.update({"labels": labels, "lint": [f.model_dump() for f in findings]})
    return pub.ref
