# The UFactory xArm7 arm in the MuJoCo tabletop (insight/sim/xarm7_model.py; model read from the
# pinned robosuite package, installed without its dependencies). The xArm twin's arm. Keys other
# than `type` and `camera` go to insight.sim.make_env.
type: sim-xarm7
control_hz: 20
camera: 64x64        # or 224x224 (the paper's two views, for GPU presets)
