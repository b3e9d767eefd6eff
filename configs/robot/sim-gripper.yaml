# The floating mocap gripper (no arm): the same robot as `sim`, named for what it is. Fast tests.
type: sim-gripper
control_hz: 20
camera: 64x64
