# Offline grounded VLM that errs like a real one: for flywheel robustness runs.
type: sim
sim:
  seed: 0
  wrong_axis_rate: 0.1
  magnitude_noise: 0.15
  oracle_false_positive_rate: 0.05
  oracle_false_negative_rate: 0.1
  done_false_positive_rate: 0.05
  done_false_negative_rate: 0.05
  latency_s: 0.0
completion:
  consecutive: 3
  check_every: 5
  warmup_steps: 10
