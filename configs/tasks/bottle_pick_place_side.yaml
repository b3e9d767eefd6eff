# Base skill: pick the bottle up with a side grasp (gripper horizontal) and place it on the target.
name: bottle_pick_place_side
instruction: pick up the yellow bottle from the side and place it on the green target
kind: base
objects:
  bottle:
    builder: bottle
    place: {x: [-0.12, 0.1], y: [-0.12, 0.05], yaw: [-3.14159, 3.14159]}
  target:
    builder: target
    params: {radius: 0.04}
    place: {x: [-0.15, 0.15], y: [-0.15, 0.1], min_dist: {bottle: 0.12}}
success:
  all:
    - object_at: {object: bottle, target: target, tol: 0.03}
    - resting: {object: bottle}
    - axis_up: {object: bottle}
plan:
  - label: move gripper to the side of the bottle
    dominant_axis: xy
    done: {near: {site: bottle_side, tol: 0.01}}
    script: {reach: {site: bottle_side, approach: [-0.08, 0, 0.02], pitch: -1.5708, clear_z: 0.2}}
  - label: close gripper
    gripper_event: close
    done: {gripper_closed: {}}
    script: {gripper: {close: true}}
  - label: lift upward
    dominant_axis: z
    direction: 1
    done: {lifted: {object: bottle, height: 0.05}}
    script: {move: {delta: [0, 0, 0.08]}}
  - label: move gripper to the target
    dominant_axis: xy
    done: {near_xy: {site: target, tol: 0.03, min_z: 0.09}}  # what the success check allows
    script: {move_to: {site: target}}
  - label: lower gripper
    dominant_axis: z
    direction: -1
    done: {tcp_below: {z: 0.062}}
    script: {lower_to: {z: 0.058}}
  - label: open gripper
    gripper_event: open
    done: {gripper_open: {}}
    script: {gripper: {close: false}}
