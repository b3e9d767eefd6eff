# DROID-style rig: JSON robot state and action, JPEG cameras as foxglove.CompressedImage (protobuf
# or JSON with base64 data). cartesian_position is [x, y, z, roll, pitch, yaw]; the action is the
# commanded absolute pose, turned into a per-step delta from the current state.
description: DROID-style JSON state/action + compressed cameras
fps: 15
stamp: log_time
state:
  topic: /robot_state
  position: "cartesian_position[0:3]"
  orientation: "cartesian_position[3:6]"
  gripper: gripper_position
action:
  source: target_pose
  target:
    topic: /action
    position: "cartesian_position[0:3]"
    orientation: "cartesian_position[3:6]"
    gripper: gripper_position
cameras:
  required: true
  streams:
    scene: {topic: /camera/exterior_1/compressed}
    wrist: {topic: /camera/wrist/compressed}
instruction:
  - {metadata: droid, key: language_instruction}
  - {sidecar: "{stem}.json", key: language_instruction}
  - {sidecar: "{stem}.txt"}
resample: {method: nearest, max_skew_s: 0.05}
