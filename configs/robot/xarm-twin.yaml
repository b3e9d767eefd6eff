# The xArm SDK twin: XArmEnv's real code path (insight/robots/xarm.py) on a simulated controller,
# arm and cameras (insight/sim/xarm_twin.py), to rehearse before connecting the real one
# (README "Real robot" > rehearsing on the twin). The arm is a 7-DoF UFactory xArm7 (robot.type
# sim-xarm7: robosuite's MJCF, the sim's hand on the flange) in the tabletop scene behind the xArm
# SDK's calls and units; its base frame is the scene's world frame. For a real cell copy
# configs/robot/xarm.yaml.
type: xarm
twin:                        # true, or these keys
  task: pick_place           # the scene when no skill names one (insight robot check / record)
  hand_guide_mm_s: [20, 0, 0]   # teach mode: the scripted hand moving the TCP
  faults: []                 # e.g. [{kind: error, code: 31, after_moves: 40}]; see Fault
ip: twin                     # any string: nothing is contacted
control_hz: 20
workspace_mm:                # the sim's box (insight/sim/env.py DEFAULT_LIMITS), mm
  min: [-300, -350, 4]
  max: [300, 300, 400]
max_tcp_speed_mm_s: 300      # the sim's caps, so sim-trained policies run as trained; on a real
max_rot_speed_deg_s: 143     # cell start at 50-100 mm/s (README: bounds calibration)
tcp_acc_mm_s2: 1000
home_mm_deg: [0, -50, 220, 180, 0, 0]   # the sim's home (insight/sim/scene.py HOME_POS, gripper down)
gripper_speed_rpm: 2000
cameras:
  scene: {source: 0, width: 64, height: 64}   # rendered at the size asked for, delivered as BGR
  wrist: {source: 2, width: 64, height: 64}
