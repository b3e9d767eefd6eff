# drawer_close on the Franka Panda arm (robot sim-panda): the same task and completion check as
# drawer_close.yaml, with a base of its own, built from drawer-open demos recorded on the arm
# (`bootstrap/drawer_close-panda`), so its datasets and checkpoints never mix with the gripper's.
# keeps_checked as in drawer_close.yaml; the arm's README row (17/25, 3f99149) predates it.
extends: drawer_close
name: drawer_close-panda
base_dataset: drawer_open-panda-primitives
robot: sim-panda
