# The floating gripper with stiff finger joint limits (`SimEnv(finger_limit_solref=...)`): MuJoCo's
# default limit, as soft as the hand's weld to its target, lets a hand pressed on a cabinet spread its
# fingers centimetres past their 4 cm range (README, the tenth 2026-12-25 session). An experiment's
# robot: every base was built with the default, and scripted demos record with the default whatever
# the preset (demo recording takes only the robot type and camera size).
extends: sim
finger_limit_solref: [0.002, 1.0]
