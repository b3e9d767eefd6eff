"""`insight segment NAME[@VER] --out NAME`: demos -> primitive-labeled episodes."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, cast

import typer

from insight.cli.common import StoreOpt, get_store, user_errors
from insight.schemas.dataset import check_name

if TYPE_CHECKING:
    from insight.schemas import DatasetRef
    from insight.segmentation.api import Method


@user_errors
def segment(
    source: Annotated[str, typer.Argument(help="Source dataset NAME or NAME@vN (ingest output).")],
    out: Annotated[str, typer.Option("--out", help="Name of the segmented dataset to publish.")],
    method: Annotated[
        str, typer.Option(help="aligner (DP, no per-demo VLM call) | vlm (paper's).")
    ] = "aligner",
    keep_whole: Annotated[
        bool, typer.Option("--keep-whole", help="Also keep each whole demo as an episode.")
    ] = False,
    preset: Annotated[str, typer.Option(help="configs/segmentation/<preset>.yaml")] = "default",
    vlm: Annotated[
        str, typer.Option(help="configs/vlm/<preset>.yaml for the plan (and the vlm method).")
    ] = "sim",
    prefect: Annotated[
        bool,
        typer.Option(
            "--prefect/--no-prefect",
            help="Run as the Prefect flow `segment` (cached, retriable, in the UI).",
        ),
    ] = True,
    store: StoreOpt = None,
) -> None:
    """Segment every demo into primitive episodes (task = primitive label, + progress)."""
    # heavy: segmentation loads LeRobot and torch (several s), insight.vlm ~50 ms; not for --help
    from insight.segmentation import load_config, segment_dataset
    from insight.vlm import VLMError, load_vlm_preset, make_vlm

    if method not in ("aligner", "vlm"):
        raise ValueError(f"unknown method {method!r} (known: aligner, vlm)")
    chosen = cast("Method", method)
    check_name(out)  # inputs checked before Prefect starts
    config, vlm_preset = load_config(preset), load_vlm_preset(vlm)
    st = get_store(store)
    st.resolve(source)
    ref: str | DatasetRef
    try:
        if prefect:  # heavy: Prefect (~1-2 s), only with --prefect
            from insight.flows.segment import segment as segment_flow
            from insight.orchestration.server import prefect_api

            with prefect_api():
                ref = segment_flow(
                    source,
                    out,
                    method=chosen,
                    keep_whole=keep_whole,
                    preset=preset,
                    vlm=vlm,
                    store=str(st.root),
                )
        else:
            ref = segment_dataset(
                st,
                source,
                out,
                method=chosen,
                vlm=make_vlm(vlm_preset, store=st),
                config=config,
                keep_whole=keep_whole,
            )
    except VLMError as e:
        raise ValueError(str(e)) from e
    rec = st.lineage(ref)
    typer.echo(
        f"{rec.ref}: {rec.num_episodes} episodes, {rec.num_frames} frames "
        f"({rec.extra['segments']} segments, method {method}, "
        f"{rec.extra['vlm_calls']['per_demo']} per-demo VLM calls)"
    )
    for f in rec.extra.get("lint", []):
        typer.echo(
            f"warning: label lint {f['kind']}: {f['labels'][0]!r} ~ {f['labels'][1]!r}", err=True
        )
