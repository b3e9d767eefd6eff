"""`film_cnn`: a small label-conditioned CNN policy for CPUs, registered with LeRobot as a plugin.

Importing this package registers the config type `film_cnn`; LeRobot's factories then find the
policy (`modeling_film_cnn.FilmCnnPolicy`) and processors by their naming convention.
"""

from insight.policy.film_cnn.configuration_film_cnn import FilmCnnConfig

__all__ = ["FilmCnnConfig"]
