"""On-disk staging of a trial's episodes until the oracle accepts (commit) or rejects it.

A trial's episodes (its gaps', and the known runs `keeps_checked` keeps) are written into
`staged/seed-<n>/` and then moved as one directory (an atomic rename) into `accepted/` or
`failed/`, so a trial's episodes land together or not at all, and failed ones never reach
training data.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np

from insight.acquisition.episode import PrimitiveEpisode
from insight.acquisition.trial import TrialResult


class TrialBuffer:
    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        for sub in ("staged", "accepted", "failed"):
            (self.root / sub).mkdir(parents=True, exist_ok=True)

    def _dir(self, where: str, seed: int) -> Path:
        return self.root / where / f"seed-{seed:07d}"

    def stage(self, result: TrialResult, episodes: list[PrimitiveEpisode]) -> Path:
        d = self._dir("staged", result.seed)
        shutil.rmtree(d, ignore_errors=True)
        d.mkdir(parents=True)
        for k, ep in enumerate(
            e for e in episodes if len(e)
        ):  # an already-complete gap has no frames
            arrays = {"states": np.stack(ep.states), "actions": np.stack(ep.actions)}
            arrays.update({f"image_{cam}": np.stack(frames) for cam, frames in ep.images.items()})
            np.savez_compressed(
                d / f"episode-{k:02d}.npz",
                label=np.array(ep.label),
                known=np.array(ep.known),
                **arrays,  # type: ignore[arg-type]  # numpy's stub: a key could be allow_pickle
            )
        (d / "trial.json").write_text(result.model_dump_json(indent=2))
        return d

    def restate(self, result: TrialResult) -> None:
        """Rewrite a staged trial's record (e.g. after an operator overrides the verdict)."""
        (self._dir("staged", result.seed) / "trial.json").write_text(
            result.model_dump_json(indent=2)
        )

    def _move(self, seed: int, where: str) -> Path:
        """Idempotent: a trial already moved (e.g. a cached re-run) stays where it is."""
        src, dst = self._dir("staged", seed), self._dir(where, seed)
        if not src.exists() and dst.exists():
            return dst
        if dst.exists():
            shutil.rmtree(dst)
        os.replace(src, dst)
        return dst

    def commit(self, seed: int) -> Path:
        return self._move(seed, "accepted")

    def reject(self, seed: int) -> Path:
        return self._move(seed, "failed")

    def forget_halted(self) -> set[int]:
        """Drop the records of trials a robot fault stopped (they did not run to an outcome), so
        a rerun runs them again; returns their seeds."""
        seeds = {r.seed for r in self.results("failed") if r.halted}
        for seed in seeds:
            shutil.rmtree(self._dir("failed", seed))
        return seeds

    def discard_staged(self) -> None:
        """Drop staging left by an interrupted run (those trials re-run)."""
        for d in (self.root / "staged").iterdir():
            shutil.rmtree(d, ignore_errors=True)

    def results(self, where: str) -> list[TrialResult]:
        return [
            TrialResult.model_validate_json((d / "trial.json").read_text())
            for d in sorted((self.root / where).iterdir())
            if (d / "trial.json").is_file()
        ]

    def episodes(self, where: str) -> list[PrimitiveEpisode]:
        out = []
        for d in sorted((self.root / where).iterdir()):
            for f in sorted(d.glob("episode-*.npz")):
                z = np.load(f)
                ep = PrimitiveEpisode(
                    label=str(z["label"]), known="known" in z.files and bool(z["known"])
                )
                ep.states = list(z["states"])
                ep.actions = list(z["actions"])
                ep.images = {
                    k[len("image_") :]: list(z[k]) for k in z.files if k.startswith("image_")
                }
                out.append(ep)
        return out

    def summary(self) -> dict:
        acc, fail = self.results("accepted"), self.results("failed")
        return {
            "trials": len(acc) + len(fail),
            "accepted": len(acc),
            "failed": len(fail),
            "causes": json.dumps(sorted({r.failure_cause() for r in fail})),
        }
