# Block flip on the Franka Panda arm (robot sim-panda): the same task as flip.yaml, with a base of
# its own, built from pick-and-place demos recorded on the arm (`bootstrap/flip-panda`), so its
# datasets and checkpoints never mix with the gripper's.
name: flip-panda
task: flip
base_tasks: [pick_place]
base_dataset: pick_place-panda-primitives
robot: sim-panda
target_successes: 20
max_trials: 60
eval_episodes: 25
retention_episodes: 10
retrain_steps: 2000
