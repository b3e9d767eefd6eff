"""Help text and small CLI contracts: what `--help` says is what the command does."""

from __future__ import annotations

from typer.testing import CliRunner

from insight import __version__
from insight.cli.main import app


def _help(*cmd: str) -> str:
    """`insight CMD --help` with the rich panel borders and line wrapping taken out."""
    res = CliRunner().invoke(app, [*cmd, "--help"])
    assert res.exit_code == 0, res.output
    return " ".join(res.output.replace("│", " ").split())


def test_train_help_keeps_the_version_brackets():
    assert "Segmented dataset NAME[@vN] (or a dataset dir)." in _help("train")


def test_record_max_attempts_default_is_said_once(tmp_path):
    text = _help("sim", "record")
    assert "Give up after this many rollouts (default: 2x episodes)." in text
    assert "episodes). [default" not in text
    res = CliRunner().invoke(
        app,
        [
            "sim",
            "record",
            "--task",
            "drawer_open",
            "--episodes",
            "2",
            "--max-attempts",
            "1",
            "--out",
            str(tmp_path),
            "--width",
            "32",
            "--height",
            "32",
        ],
    )
    assert (
        res.exit_code == 2
        and "only 1 of 2 drawer_open demos succeeded within 1 attempts" in res.output
    )


def test_play_seed_has_help():
    assert "--seed <int> Seed of the rollout" in _help("sim", "play")


def test_version():
    res = CliRunner().invoke(app, ["--version"])
    assert res.exit_code == 0 and res.output == f"insight {__version__}\n"


def test_flywheel_takes_retention_episodes():
    assert "--retention-episodes <int> Episodes per base task for the retention check." in _help(
        "flywheel"
    )


def test_flywheel_takes_a_training_seed():
    assert "--train-seed <int> Seed of the retrain" in _help("flywheel")


def test_store_ls_unknown_kind_is_a_one_line_error(tmp_store):
    res = CliRunner().invoke(app, ["store", "ls", "--kind", "foo"])
    assert res.exit_code == 2
    assert res.output == "error: --kind 'foo': not a kind (valid: dataset, checkpoint, report)\n"
    assert CliRunner().invoke(app, ["store", "ls", "--kind", "dataset"]).exit_code == 0
