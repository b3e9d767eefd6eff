# Offline backend grounded in the simulator, with no errors: every answer is the privileged
# truth (plan = the task YAML, gap motion = the exact solution, oracle = the success predicate).
# An upper bound, not a VLM: figures made with it say so.
type: sim
sim:
  seed: 0
completion:
  consecutive: 2
  check_every: 5
  warmup_steps: 10
