# The Franka Panda arm in the MuJoCo tabletop (insight/sim/panda_env.py; model from the pinned
# gymnasium-robotics package). Keys other than `type` and `camera` go to insight.sim.make_env.
type: sim-panda
control_hz: 20
camera: 64x64        # or 224x224 (the paper's two views, for GPU presets)
