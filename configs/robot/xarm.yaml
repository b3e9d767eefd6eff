# UFactory xArm (6-DoF) with the xArm gripper, one exterior ("scene") and one wrist camera.
# Safety keys (workspace_mm, max_tcp_speed_mm_s, max_rot_speed_deg_s) and home_mm_deg have NO
# defaults: measure them on your cell (README "Real robot" > bounds calibration).
type: xarm
ip: 192.168.1.208            # control box address (UFactory Studio > Settings > Network)
control_hz: 20               # the rate policies were trained at
workspace_mm:                # TCP box in the base frame; every command is clipped into it
  min: [250, -250, 30]
  max: [550, 250, 350]
max_tcp_speed_mm_s: 100      # TCP speed cap (software clip per step + controller speed)
max_rot_speed_deg_s: 45      # rotation cap, applied per control step
tcp_acc_mm_s2: 1000
home_mm_deg: [400, 0, 250, 180, 0, 0]   # x, y, z mm, roll, pitch, yaw deg; must lie in the box
gripper_speed_rpm: 2000
cameras:
  scene: {source: 0, width: 64, height: 64}     # OpenCV device index, or a URL/path string
  wrist: {source: 2, width: 64, height: 64}     # kind: realsense + source: "<serial>" needs pyrealsense2
