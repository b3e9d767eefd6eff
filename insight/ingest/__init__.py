"""Teleop MCAP recordings -> versioned LeRobot v3 datasets (see docs/CONTRACTS.md)."""

from insight.ingest.cache import FileManifest, decode_cached
from insight.ingest.decode import Episode, decode_file
from insight.ingest.errors import IngestError, IngestFailed
from insight.ingest.mcapio import read_ground_truth
from insight.ingest.pipeline import FileOutcome, IngestReport, collect_inputs, ingest_files
from insight.ingest.profile import Profile, load_profile
from insight.ingest.sources import episode_sources

__all__ = [
    "Episode",
    "FileManifest",
    "FileOutcome",
    "IngestError",
    "IngestFailed",
    "IngestReport",
    "Profile",
    "collect_inputs",
    "decode_cached",
    "decode_file",
    "episode_sources",
    "ingest_files",
    "load_profile",
    "read_ground_truth",
]
