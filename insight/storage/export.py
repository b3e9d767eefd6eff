"""Export a dataset version as a standalone LeRobot dataset folder, ready for the Hugging Face Hub.

The folder holds what `LeRobotDataset(repo_id, root=folder)` loads and `push_to_hub` uploads:
`meta/` (info.json, stats, tasks, episodes), `data/`, `videos/`, a dataset card `README.md`
(LeRobot's template naming `repo_id`, tagged `LeRobot` and `insight`, with the version's lineage as
its description) and the lineage record itself as `meta/insight_lineage.json`. The store's own
bookkeeping (`lineage.json` at the root, the empty `images/` frame buffers LeRobot leaves behind,
which `push_to_hub` skips anyway) stays out. Files are copied, never linked, so editing the export
cannot change the store.
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
from collections.abc import Sequence
from pathlib import Path

from insight.schemas import DatasetRef, LineageRecord
from insight.storage.card import lineage_markdown
from insight.storage.store import Store, StoreError

#: what a LeRobot v3 dataset root holds (the rest of a version directory is the store's)
DATASET_PARTS = ("meta", "data", "videos")
CARD_TAGS = ("insight",)


def check_repo_id(repo_id: str) -> str:
    """`ORG/NAME` as the Hub accepts it, or a one-line ValueError."""
    from huggingface_hub.errors import HFValidationError
    from huggingface_hub.utils import validate_repo_id

    if repo_id.count("/") != 1 or not all(repo_id.split("/")):
        raise ValueError(f"--repo-id {repo_id!r}: expected ORG/NAME (a Hugging Face dataset repo)")
    try:
        validate_repo_id(repo_id)
    except HFValidationError as e:
        raise ValueError(f"--repo-id {repo_id!r}: {str(e).splitlines()[0]}") from None
    return repo_id


def _check_dataset(store: Store, ref: str | DatasetRef) -> tuple[LineageRecord, Path, dict]:
    rec = store.lineage(ref)
    if rec.kind != "dataset":
        raise StoreError(
            f"{rec.ref} is a {rec.kind}, not a dataset: export takes a dataset version "
            "(insight store ls --kind dataset)"
        )
    src = store.path(rec.ref)
    info_file = src / "meta" / "info.json"
    try:
        info = json.loads(info_file.read_text())
    except (OSError, ValueError) as e:
        raise StoreError(f"{rec.ref}: no readable LeRobot meta/info.json ({e})") from None
    from lerobot.datasets.dataset_metadata import CODEBASE_VERSION

    if info.get("codebase_version") != CODEBASE_VERSION:
        raise StoreError(
            f"{rec.ref}: LeRobot codebase_version {info.get('codebase_version')!r}, "
            f"this LeRobot writes {CODEBASE_VERSION!r}"
        )
    missing = [p for p in ("meta", "data") if not (src / p).is_dir()]
    if missing:
        raise StoreError(f"{rec.ref}: not a complete LeRobot dataset (no {', '.join(missing)}/)")
    return rec, src, info


def card_text(rec: LineageRecord, root: Path, repo_id: str, tags: Sequence[str] = ()) -> str:
    """The card LeRobot's `push_to_hub` writes for `root` under `repo_id`, with the lineage."""
    from lerobot.datasets.io_utils import load_info
    from lerobot.datasets.utils import create_lerobot_dataset_card

    card = create_lerobot_dataset_card(
        tags=list(dict.fromkeys([*CARD_TAGS, *tags])),
        dataset_info=load_info(root),
        license="apache-2.0",
        repo_id=repo_id,
        dataset_description=lineage_markdown(rec),
    )
    return str(card)


def export_dataset(
    store: Store,
    ref: str | DatasetRef,
    repo_id: str,
    out: Path,
    tags: Sequence[str] = (),
    verify: bool = True,
) -> DatasetRef:
    """Write dataset version `ref` to the new folder `out` (absent or empty) as the LeRobot dataset
    `repo_id`; with `verify`, load it with LeRobotDataset before it appears at `out`."""
    repo_id = check_repo_id(repo_id)
    rec, src, _ = _check_dataset(store, ref)
    out = Path(out).expanduser().absolute()
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise StoreError(f"{out} exists and is not an empty folder: export writes a new one")
    if out == src or src in out.parents or out in src.parents or store.root in out.parents:
        raise StoreError(f"{out} is inside the store {store.root}: export writes outside it")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.export-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    try:
        tmp.mkdir()
        for part in DATASET_PARTS:
            if (src / part).is_dir():
                shutil.copytree(src / part, tmp / part)
        (tmp / "meta" / "insight_lineage.json").write_text(rec.model_dump_json(indent=2) + "\n")
        (tmp / "README.md").write_text(card_text(rec, tmp, repo_id, list(tags)))
        if verify:
            _load(repo_id, tmp, rec)
        if out.exists():
            out.rmdir()
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return rec.ref


def _load(repo_id: str, root: Path, rec: LineageRecord) -> None:
    """Open the export as LeRobot will (offline: every file must be there) and read one frame."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    try:
        ds = LeRobotDataset(repo_id, root=root)
        n = len(ds)
        if n:
            ds[n - 1]
    except Exception as e:  # a version LeRobot cannot read back: say so, in one line
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise StoreError(f"{rec.ref}: the export does not load with LeRobotDataset: {msg}") from e
    if rec.num_frames and n != rec.num_frames:
        raise StoreError(f"{rec.ref}: the export has {n} frames, the record says {rec.num_frames}")
