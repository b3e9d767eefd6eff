# Block flip on the Franka Panda arm (robot sim-panda): the same task as flip.yaml, with a base of
# its own, built from pick-and-place demos recorded on the arm (`bootstrap/flip-panda`), so its
# datasets and checkpoints never mix with the gripper's.
extends: flip
name: flip-panda
base_dataset: pick_place-panda-primitives
robot: sim-panda
