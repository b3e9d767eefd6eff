# The project's own recorder layout (insight/robots/recorder.py, DemoRecorder).
description: InSight DemoRecorder / sim recordings
fps: 20
stamp: log_time
state:
  topic: /robot/state
  position: ee_position
  orientation: ee_rpy
  gripper: gripper
action:
  source: command
  command: {topic: /robot/action, field: action}
cameras:
  required: true
  streams:
    scene: {topic: /camera/scene/compressed, format: compressed, stamp: timestamp}
    wrist: {topic: /camera/wrist/compressed, format: compressed, stamp: timestamp}
instruction:
  - {metadata: insight, key: task}
  - {sidecar: "{stem}.txt"}
resample: {method: hold, max_skew_s: 0.06}
