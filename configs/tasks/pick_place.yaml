# Base skill: top-grasp pick-and-place of a block lying on its side (peg horizontal).
name: pick_place
instruction: pick up the red block and place it on the green target
kind: base
objects:
  block:
    builder: block
    place: {x: [-0.12, 0.12], y: [-0.12, 0.05], yaw: [-3.14159, 3.14159], side: true}
  target:
    builder: target
    place: {x: [-0.15, 0.15], y: [-0.15, 0.1], min_dist: {block: 0.1}}
success:
  all:
    - object_at: {object: block, target: target, tol: 0.03}
    - resting: {object: block}
plan:
  - label: move gripper to the block
    dominant_axis: xy
    done: {near: {site: block, tol: 0.01}}
    script: {reach: {site: block, align: block}}
  - label: close gripper
    gripper_event: close
    done: {gripper_closed: {}}
    script: {gripper: {close: true}}
  - label: lift upward
    dominant_axis: z
    direction: 1
    done: {lifted: {object: block, height: 0.05}}
    script: {move: {delta: [0, 0, 0.1]}}
  - label: move gripper to the target
    dominant_axis: xy
    done: {near_xy: {site: target, tol: 0.03, min_z: 0.04}}  # what the success check allows
    script: {move_to: {site: target}}
  - label: lower gripper
    dominant_axis: z
    direction: -1
    done: {tcp_below: {z: 0.03}}
    script: {lower_to: {z: 0.024}}
  - label: open gripper
    gripper_event: open
    done: {gripper_open: {}}
    script: {gripper: {close: false}}
