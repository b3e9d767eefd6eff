# Foxglove protobuf schemas: PoseInFrame for the end effector, CompressedImage cameras.
# Foxglove has no gripper message: the gripper is JSON {"position": 0..1} on /gripper.
description: foxglove PoseInFrame + CompressedImage (+ JSON gripper)
fps: 20
stamp: log_time
state:
  topic: /ee_pose
  position: pose.position
  orientation: pose.orientation
  orientation_format: quat_xyzw
  stamp: timestamp
gripper:
  topic: /gripper
  field: position
action:
  source: pose_delta
cameras:
  required: true
  streams:
    scene: {topic: /camera/scene, stamp: timestamp}
    wrist: {topic: /camera/wrist, stamp: timestamp}
instruction:
  - {metadata: task, key: instruction}
  - {sidecar: "{stem}.txt"}
