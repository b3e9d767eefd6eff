"""Registers InSight's `film_cnn` policy type with LeRobot when its plugin discovery imports
this."""

from insight.policy.film_cnn import *  # noqa: F401,F403 - importing registers the config and policy
