# The default sim VLM with every error rate, noise and boundary width doubled: a robustness check.
extends: sim
sim:
  error_scale: 2.0
