# Base skill: pick the capped bottle up by its cap (top grasp) and place it on the target.
name: bottle_pick_place_top
instruction: pick up the yellow bottle by its cap and place it on the green target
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
  - label: move gripper above the bottle cap
    dominant_axis: xy
    done: {near: {site: bottle_cap, tol: 0.01}}
    script: {reach: {site: bottle_cap}}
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
    done: {near_xy: {site: target, tol: 0.03, min_z: 0.1}}  # what the success check allows
    script: {move_to: {site: target}}
  - label: lower gripper
    dominant_axis: z
    direction: -1
    done: {tcp_below: {z: 0.12}}
    script: {lower_to: {z: 0.117}}
  - label: open gripper
    gripper_event: open
    done: {gripper_open: {}}
    script: {gripper: {close: false}}
