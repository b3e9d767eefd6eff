# drawer_close with stiff finger joint limits (robot sim-stiff-fingers), from the gripper's
# drawer_open base (recorded with the default limits; a drawer_open demo replayed with the stiff
# ones ended within 1e-7 of it): how the drawer fares when a pressed hand cannot spread its fingers
# past their range. Its datasets and checkpoints carry this name, apart from drawer_close's.
extends: drawer_close
name: drawer_close-stiff-fingers
robot: sim-stiff-fingers
