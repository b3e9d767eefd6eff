# ROS 2 bag recorded to MCAP (CDR): geometry_msgs/PoseStamped for the end effector,
# sensor_msgs/JointState for the gripper finger width (0.08 m open .. 0 m closed),
# sensor_msgs/CompressedImage or sensor_msgs/Image cameras (optional: state-only bags are fine).
# Actions are computed from pose deltas. Times come from the message headers.
description: ROS 2 PoseStamped + JointState gripper + CompressedImage/Image
fps: 20
stamp: header.stamp
state:
  topic: /ee_pose
  position: pose.position
  orientation: pose.orientation
  orientation_format: quat_xyzw
gripper:
  topic: /gripper/joint_states
  field: "position[0]"
  range: [0.08, 0.0]
action:
  source: pose_delta
cameras:
  required: false
  streams:
    scene: {topic: /camera/scene/image_raw/compressed, format: compressed}
    wrist: {topic: /camera/wrist/image_raw, format: raw}
instruction:
  - {topic: /task, field: data}
  - {metadata: task, key: instruction}
  - {sidecar: "{stem}.txt"}
resample: {method: nearest, max_skew_s: 0.05}
