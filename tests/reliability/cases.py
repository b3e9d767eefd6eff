"""Case families for the reliability suite (fast, in-process) and `benchmarks/reliability.py` (more
of each, plus kill -9). Every family draws from a seeded `numpy` generator, so a run is
repeatable."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from tests.ingest import recordings as rec
from tests.reliability.faults import read_only
from tests.reliability.harness import (
    Case,
    clean_or_traceback,
    cli_outcome,
    mkdir,
    snapshot,
    store_problems,
)

# ---- MCAP files ------------------------------------------------------------------------------


def _json_mutations() -> dict[str, object]:
    """name -> replacement for one number in a JSON message (or bytes for the whole message)."""
    return {
        "nan": math.nan,
        "inf": math.inf,
        "-inf": -math.inf,
        "huge": 1e308,
        "string": "1.5",
        "null": None,
        "list": [1.0, 2.0],
        "object": {"x": 1},
        "bool": True,
        "bytes:garbage": b"\x00\xff{",
        "bytes:empty": b"",
        "bytes:list": b"[]",
        "bytes:deep": b"[" * 50_000 + b"]" * 50_000,
        "bytes:not-utf8": b'{"ee_position": "\xff"}',
    }


def _mutate_json(data: bytes, rng: np.random.Generator, what: object) -> bytes:
    if isinstance(what, bytes):
        return what
    msg = json.loads(data)
    key = sorted(msg)[int(rng.integers(len(msg)))]
    if isinstance(msg[key], list) and msg[key]:
        msg[key][int(rng.integers(len(msg[key])))] = what
    else:
        msg[key] = what
    return json.dumps(msg).encode()


def _decode_outcome(path: Path, profile: str) -> tuple[str, str]:
    from insight.ingest.decode import decode_file
    from insight.ingest.errors import IngestError
    from insight.ingest.profile import load_profile

    prof = load_profile(profile)
    try:
        ep = decode_file(path, prof)
    except IngestError as e:
        return clean_or_traceback(e)
    arrays = [ep.state, ep.action, *ep.images.values()]
    if not all(np.all(np.isfinite(a)) for a in arrays[:2]) or ep.state.shape[1:] != (7,):
        return "unsafe", f"decoded non-finite or misshapen values from {path.name}"
    if np.abs(ep.state[:, :3]).max() > prof.limits.position_m:
        return "unsafe", f"position beyond limits.position_m from {path.name}"
    return "ok", f"decoded {ep.num_frames} frames"


class Recordings:
    """Good recordings of each layout, written once; cases copy and damage them."""

    def __init__(self, root: Path) -> None:
        self.root = mkdir(root)
        self.insight = self.root / "insight.mcap"
        rec.write_insight(self.insight)
        self.foxglove = self.root / "foxglove.mcap"
        rec.write_foxglove(self.foxglove)
        self.droid = self.root / "droid.mcap"
        rec.write_droid(self.droid, task="")  # instruction from its sidecar
        (self.root / "droid.json").write_text(
            json.dumps({"language_instruction": "open the drawer"})
        )


def mcap_cases(rng: np.random.Generator, recs: Recordings, work: Path, n: int) -> list[Case]:
    """Truncated, bit-flipped, field-mutated and protobuf-garbled files; broken sidecars."""
    cases: list[Case] = []
    muts = _json_mutations()
    sources = [(recs.insight, "insight"), (recs.foxglove, "foxglove"), (recs.droid, "droid")]
    for i in range(n):
        src, profile = sources[i % len(sources)]
        out = mkdir(work / f"m{i}") / src.name
        kind = ("truncate", "flip", "json", "protobuf", "sidecar")[int(rng.integers(5))]
        if kind == "json" and profile == "foxglove":
            kind = "protobuf"
        if kind == "protobuf" and profile == "droid":
            kind = "json"
        if kind == "sidecar" and profile != "droid":
            kind = "truncate"
        seed = int(rng.integers(2**31))
        cases.append(
            Case("mcap", f"{profile}-{kind}-{i}", _mcap_case(src, out, profile, kind, seed, muts))
        )
    return cases


def _mcap_case(src: Path, out: Path, profile: str, kind: str, seed: int, muts: dict):
    def run() -> tuple[str, str]:
        rng = np.random.default_rng(seed)
        data = src.read_bytes()
        if profile == "droid":
            shutil.copy(src.with_suffix(".json"), out.with_suffix(".json"))
        if kind == "truncate":
            out.write_bytes(data[: int(rng.integers(0, len(data)))])
        elif kind == "flip":
            b = bytearray(data)
            for _ in range(int(rng.integers(1, 8))):
                b[int(rng.integers(len(b)))] ^= 1 << int(rng.integers(8))
            out.write_bytes(bytes(b))
        elif kind == "json":
            name = sorted(muts)[int(rng.integers(len(muts)))]
            topics = {
                "insight": ("/robot/state", "/robot/action"),
                "droid": ("/robot_state", "/action"),
            }[profile]
            topic, at = topics[int(rng.integers(2))], int(rng.integers(30))
            rec.rewrite_messages(
                src,
                out,
                lambda t, i, d: _mutate_json(d, rng, muts[name]) if (t, i) == (topic, at) else d,
            )
        elif kind == "protobuf":
            topic = "/ee_pose" if profile == "foxglove" else "/camera/scene/compressed"
            at, garbage = int(rng.integers(30)), rng.bytes(int(rng.integers(1, 64)))
            rec.rewrite_messages(src, out, lambda t, i, d: garbage if (t, i) == (topic, at) else d)
        else:  # sidecar
            out.write_bytes(data)
            side = out.with_suffix(".json")
            choice = int(rng.integers(7))
            if choice == 6:
                side.unlink()
                side.mkdir()  # a directory where the sidecar should be
            else:
                side.write_bytes(
                    [
                        b'{"language_instruction": "op',
                        b"[1]",
                        b"\xff\xfe",
                        b"{}",
                        b'{"language_instruction": 7}',
                        b"[" * 50_000,
                    ][choice]
                )
        return _decode_outcome(out, profile)

    return run


def batch_case(recs: Recordings, work: Path, seed: int) -> Case:
    """A good file and a damaged one in one ingest: the good one must land, the store stay
    intact."""

    def run() -> tuple[str, str]:
        from insight.ingest import IngestFailed, ingest_files
        from insight.storage import open_store

        rng = np.random.default_rng(seed)
        d = mkdir(work / f"batch{seed}")
        shutil.copy(recs.insight, d / "good.mcap")
        data = recs.insight.read_bytes()
        (d / "bad.mcap").write_bytes(data[: int(rng.integers(len(data)))])
        store = open_store(work / f"batch{seed}-store")
        before = snapshot(store)
        try:
            report = ingest_files([d], "batch", store=store)
        except IngestFailed as e:
            return "data loss", f"the good file was not published: {e}"
        if report.count("decoded") != 1 or store.lineage(report.ref).num_episodes != 1:
            return "data loss", f"outcomes {[f.status for f in report.files]}"
        if problems := store_problems(store, before):
            return "data loss", "; ".join(problems)
        return "ok", f"published {report.ref}, bad file {report.files[0].status}"

    return Case("mcap", f"batch-{seed}", run)


# ---- names and paths -------------------------------------------------------------------------

BAD_NAMES = [
    "a\n",
    "A",
    "../x",
    "x/y",
    "",
    " ",
    "a" * 65,
    "é",
    "-a",
    "a b",
    "a@v1",
    ".",
    "..",
    "a\tb",
    "\u202ex",
    "x" * 10_000,
]
BAD_REFS = [
    "x@vNaN",
    "@v1",
    "x@v-1",
    "x@v99999999999999999999",
    "x@@v1",
    "x@v1@v2",
    "x\n@v1",
    "x@v 1",
]


def name_cases(work: Path) -> list[Case]:
    from insight.cli.main import app

    runner = CliRunner()
    store = mkdir(work / "names-store")
    (work / "a-file").write_text("")
    mcap = mkdir(work / "names-in")
    rec.write_insight(mcap / "d.mcap", n=12)
    fake_ds = mkdir(work / "fake-ds" / "meta")
    (fake_ds / "info.json").write_text("{}")

    def cli(args: list[str], want_ok: bool = False) -> Case:
        def run() -> tuple[str, str]:
            kind, detail = cli_outcome(runner.invoke(app, args), want_ok=want_ok)
            if kind == "clean" and any((store / s).exists() for s in ("datasets", "checkpoints")):
                return "data loss", "a refused command left a version behind"
            return kind, detail

        return Case(
            "names", " ".join(a.encode("unicode_escape").decode()[:24] for a in args[:3]), run
        )

    cases = [
        cli(["ingest", str(mcap), "-d", n, "--no-prefect", "--store", str(store)])
        for n in BAD_NAMES
    ]
    cases += [cli(["store", "show", r, "--store", str(store)]) for r in BAD_REFS]
    cases += [cli(["lineage", r, "--store", str(store)]) for r in BAD_REFS[:3]]
    cases += [
        cli(["train", str(fake_ds.parent), "--out", n, "--store", str(store)])
        for n in ["../../escape", "/abs", "a\n", "UP"]
    ]
    for bad_root in [work / "a-file", work / "a-file" / "below", Path("/proc/no-store")]:
        cases += [
            cli(
                [*args, "--store", str(bad_root)],
                want_ok=args == ["store", "ls"] and bad_root.parent.is_dir(),
            )
            for args in (
                ["store", "ls"],
                ["store", "gc"],
                ["store", "show", "x"],
                ["ingest", str(mcap), "-d", "x", "--no-prefect"],
            )
        ]
    cases.append(Case("names", "read-only store", lambda: _read_only_case(runner, app, work, mcap)))
    return cases


def _read_only_case(runner, app, work: Path, mcap: Path) -> tuple[str, str]:
    ro = mkdir(work / "ro-store")
    with read_only(ro) as enforced:
        if not enforced:
            return "ok", "skipped: cannot make a directory read-only here"
        result = runner.invoke(
            app, ["ingest", str(mcap), "-d", "x", "--no-prefect", "--store", str(ro)]
        )
        kind, detail = cli_outcome(result)
        if list(ro.iterdir()):
            return "data loss", "wrote into a read-only store"
        return kind, detail


# ---- a hostile chat server -------------------------------------------------------------------

GAP_OK = {
    "current_state": "a",
    "target_state": "b",
    "reasoning": "c",
    "axis": "dx",
    "signed_magnitude_m": 0.05,
    "signed_magnitude_deg": 0.0,
    "already_complete": False,
}


def _gap(**over) -> str:
    return json.dumps({**GAP_OK, **over})


def chat_replies() -> dict[str, list]:
    """name -> scripted replies (tests.vlm.server.Reply or model text)."""
    from tests.vlm.server import Reply

    nan_text = _gap().replace("0.05", "NaN")
    return {
        "html": [Reply(raw=b"<html>502</html>", content_type="text/html")] * 3,
        "truncated": [Reply(raw=b'{"choices": [{"mess')] * 3,
        "empty": [Reply(raw=b"")] * 3,
        "not-utf8": [Reply(raw=b"\xff\xfe\xfd")] * 3,
        "wrong-envelope": [Reply(raw=b'{"choices": 1, "candidates": {"a": 1}}')],
        "deep-envelope": [Reply(raw=b"[" * 20_000 + b"]" * 20_000)] * 3,
        "huge-content": [_gap(reasoning="x" * 3_000_000)] * 2,
        "nan-magnitude": [nan_text] * 2,
        "inf-magnitude": [_gap().replace("0.05", "Infinity")] * 2,
        "over-bound": [_gap(signed_magnitude_m=5.0)] * 2,
        "string-magnitude": [_gap(signed_magnitude_m="far")] * 2,
        "two-axes": [_gap(signed_magnitude_deg=10.0)] * 2,
        "unknown-axis": [_gap(axis="dw")] * 2,
        "prose": ["Sure! I would move left a bit."] * 2,
        "deep-content": ["[" * 20_000 + "]" * 20_000] * 2,
        "status-400": [Reply(status=400)],
        "status-401": [Reply(status=401)],
        "status-404": [Reply(status=404)],
        "status-429-forever": [Reply(status=429, headers={"Retry-After": "1e9"})] * 3,
        "status-500": [Reply(status=500)] * 3,
        "slow": [Reply(content=_gap(), delay_s=1.5)] * 3,
        "flaky-then-ok": [Reply(status=503), Reply(raw=b"<html>"), _gap()],
    }


def chat_cases(server, names: list[str]) -> list[Case]:
    replies = chat_replies()
    return [
        Case("chat", f"{backend}-{name}", _chat_case(server, backend, replies[name]))
        for backend in ("openai", "gemini")
        for name in names
    ]


def _chat_case(server, backend: str, script: list):
    def run() -> tuple[str, str]:
        from insight.vlm import VLMError, make_vlm

        server.script.clear()
        server.push(*script)
        vlm = make_vlm(
            {
                "type": backend,
                "model": "m",
                "timeout_s": 0.5,
                "base_url": server.url + ("/v1" if backend == "openai" else ""),
                "retry": {"max_retries": 2, "backoff_s": 0.01, "max_backoff_s": 0.05},
            }
        )
        images = (np.zeros((16, 16, 3), np.uint8), np.full((16, 16, 3), 9, np.uint8))
        try:
            gap = vlm.propose_gap("push the block", images)
        except VLMError as e:
            return clean_or_traceback(e)
        m = gap.magnitude
        if (
            not math.isfinite(m)
            or abs(gap.signed_magnitude_m) > vlm.config.bounds.max_translation_m
            or abs(gap.signed_magnitude_deg) > vlm.config.bounds.max_rotation_deg
        ):
            return "unsafe", f"accepted a proposal with magnitude {m}"
        return "ok", f"{gap.axis} {m:.3f}"

    return run


# ---- the arm ---------------------------------------------------------------------------------


def safety_cases(rng: np.random.Generator, n: int) -> list[Case]:
    kinds = (
        "random",
        "wall",
        "oscillate",
        "spin",
        "nan-action",
        "nan-pose",
        "band-start",
        "outside-start",
        "home",
        "outside-home",
        "gripper",
    )
    return [
        Case(
            "safety",
            f"{kinds[i % len(kinds)]}-{i}",
            _safety_case(kinds[i % len(kinds)], int(rng.integers(2**31))),
        )
        for i in range(n)
    ]


def _safety_case(kind: str, seed: int):
    def run() -> tuple[str, str]:
        from tests.reliability.arm import run_stream

        return run_stream(kind, np.random.default_rng(seed))

    return run
