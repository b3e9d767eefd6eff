# Default robot: the MuJoCo simulation (insight.sim). Keys other than `type` go to insight.sim.make_env.
type: sim
control_hz: 20
width: 64
height: 64
