# Offline VLM grounded in the simulator (no network, error model off).
type: sim
sim:
  seed: 0
completion:
  consecutive: 2
  check_every: 5
  warmup_steps: 10
