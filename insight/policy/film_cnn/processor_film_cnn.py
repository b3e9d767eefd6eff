"""Pre/post-processing of `film_cnn`: LeRobot's default pipeline (batch, device, (un)normalize).

The label stays a string in the batch (`task`); the model hashes it itself.
"""

from __future__ import annotations

from lerobot.processor import make_default_pre_post_processors

from insight.policy.film_cnn.configuration_film_cnn import FilmCnnConfig


def make_film_cnn_pre_post_processors(config: FilmCnnConfig, dataset_stats: dict | None = None):
    return make_default_pre_post_processors(config, dataset_stats, normalizer_device=config.device)
