"""`insight store ...` and `insight lineage`: inspect the versioned store."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table
from rich.tree import Tree

from insight.cli.common import StoreOpt, get_store, user_errors
from insight.ingest.cache import prune_cache
from insight.storage.bundle import export_bundle, import_bundle
from insight.storage.export import export_dataset
from insight.storage.store import KINDS

app = typer.Typer(
    help="Inspect and maintain the versioned dataset/checkpoint store.", no_args_is_help=True
)
console = Console(width=None if sys.stdout.isatty() else 160)  # piped output: do not cut names


@app.command("ls")
@user_errors
def ls(
    kind: str = typer.Option(None, help=f"Only this kind: {' | '.join(KINDS)}."),
    store: StoreOpt = None,
) -> None:
    """List every published version."""
    if kind is not None and kind not in KINDS:
        raise ValueError(f"--kind {kind!r}: not a kind (valid: {', '.join(KINDS)})")
    s = get_store(store)
    table = Table("version", "kind", "stage", "holds", "parents", "created")
    for r in s.list(kind):
        table.add_row(
            str(r.ref),
            r.kind,
            r.stage,
            r.summary(),
            ", ".join(map(str, r.parents)) or "none",
            r.created.strftime("%Y-%m-%d %H:%M:%S"),
        )
    console.print(table)


@app.command("show")
@user_errors
def show(ref: str = typer.Argument(..., help="NAME or NAME@vN"), store: StoreOpt = None) -> None:
    """Show one version's lineage record and location."""
    s = get_store(store)
    rec = s.lineage(ref)
    console.print(f"[bold]{rec.ref}[/bold] ({rec.kind}) at {s.path(rec.ref)}")
    console.print_json(rec.model_dump_json(exclude={"ref"}))


@app.command("gc")
@user_errors
def gc(store: StoreOpt = None) -> None:
    """Remove staging left by crashed writers, uncatalogued version dirs and broken ingest \
cache entries."""
    st = get_store(store)
    removed = st.gc() + prune_cache(st.root)
    console.print(f"removed {len(removed)} item(s)")
    for p in removed:
        console.print(f"  {p}")


@app.command("bundle")
@user_errors
def bundle(
    refs: list[str] = typer.Argument(..., help="Versions NAME@vN to put in the bundle."),
    out: Path = typer.Option(..., help="New folder to write the bundle into."),
    store: StoreOpt = None,
) -> None:
    """Copy versions with their lineage records into a folder (e.g. a base policy and its \
dataset, to ship)."""
    done = export_bundle(get_store(store), refs, out)
    console.print(f"bundled {', '.join(map(str, done))} into {out}")


@app.command("import")
@user_errors
def import_(
    path: Path = typer.Argument(..., help="A bundle folder (insight store bundle)."),
    store: StoreOpt = None,
) -> None:
    """Adopt a bundle's versions under their own NAME@vN, lineage unchanged (present and \
identical: kept)."""
    done = import_bundle(get_store(store), path)
    console.print(f"imported {', '.join(map(str, done))}")


@app.command("export")
@user_errors
def export(
    ref: Annotated[str, typer.Argument(help="A dataset version NAME@vN (NAME alone: the latest).")],
    repo_id: Annotated[str, typer.Option(help="Hugging Face dataset repo ORG/NAME it is for.")],
    out: Annotated[Path, typer.Option(help="New (or empty) folder to write the dataset into.")],
    tag: Annotated[list[str] | None, typer.Option(help="Extra card tag (repeatable).")] = None,
    store: StoreOpt = None,
) -> None:
    """Write a dataset version as a standalone LeRobot dataset (card included), loadable with
    LeRobotDataset(REPO_ID, root=OUT) and ready for its push_to_hub; the store is not changed."""
    done = export_dataset(get_store(store), ref, repo_id, out, tags=tag or [])
    console.print(f"exported {done} as {repo_id} into {out}")
    console.print(
        f"load: LeRobotDataset({repo_id!r}, root={str(out)!r}); push: that dataset's "
        ".push_to_hub() (needs a Hub token and HF_HUB_OFFLINE unset)"
    )


@user_errors
def lineage(ref: str = typer.Argument(..., help="NAME or NAME@vN"), store: StoreOpt = None) -> None:
    """Print the ancestry of a version down to its source files; a shared ancestor is \
printed once."""
    s = get_store(store)
    seen: set[str] = set()

    def add(node: Tree, tree: dict) -> None:
        rec = tree["record"]
        if rec is None:  # an imported version's ancestor, not in this store
            node.add(f"[bold]{tree['ref']}[/bold] [dim](not in this store)[/dim]")
            return
        if str(rec.ref) in seen:
            node.add(f"[bold]{rec.ref}[/bold] [dim](shown above)[/dim]")
            return
        seen.add(str(rec.ref))
        branch = node.add(
            f"[bold]{rec.ref}[/bold] {rec.kind} by {rec.stage} "
            f"({rec.summary()}, {rec.code_version})"
        )
        for src in rec.sources:
            branch.add(f"[dim]{src.path} sha256:{src.sha256[:12]}[/dim]")
        for p in tree["parents"]:
            add(branch, p)

    root = Tree("lineage")
    add(root, s.ancestry(ref))
    console.print(root)
