# Base skill: pick the capped bottle up by its cap (top grasp) and place it beside the bowl.
# The bowl is the place target, as on the paper's table (its labels include "move gripper to the
# side of the bowl", known from these demos in its twist-then-pour plan): "the side of the bowl"
# is 11.5 cm to its -x, where the pour carries the bottle too.
name: bottle_pick_place_top
instruction: pick up the yellow bottle by its cap and place it beside the bowl
kind: base
objects:
  bottle:
    builder: bottle
    place: {x: [-0.12, 0.02], y: [-0.12, 0.05], yaw: [-3.14159, 3.14159]}
  bowl:
    builder: bowl
    place: {x: [0.02, 0.15], y: [-0.12, 0.1], min_dist: {bottle: 0.15}}
success:
  all:
    - object_at: {object: bottle, target: bowl, offset: [-0.115, 0], tol: 0.03}
    - resting: {object: bottle}
    - axis_up: {object: bottle}
plan:
  - label: move gripper above the bottle cap
    dominant_axis: xy
    done: {near: {site: bottle_cap_grip, tol: 0.01}}
    script: {reach: {site: bottle_cap_grip}}  # see objects.CAP_GRIP_Z
  - label: close gripper
    gripper_event: close
    done: {gripper_closed: {}}
    script: {gripper: {close: true}}
  - label: lift upward
    dominant_axis: z
    direction: 1
    done: {lifted: {object: bottle, height: 0.05}}
    script: {move: {delta: [0, 0, 0.08]}}
  - label: move gripper to the side of the bowl
    dominant_axis: xy
    done: {near_xy: {site: bowl, offset: [-0.115, 0], tol: 0.03, min_z: 0.1}}  # what success allows
    script: {move_to: {site: bowl, offset: [-0.115, 0, 0]}}
  - label: lower gripper
    dominant_axis: z
    direction: -1
    done: {tcp_below: {z: 0.12}}
    script: {lower_to: {z: 0.117}}
  - label: open gripper
    gripper_event: open
    done: {gripper_open: {}}
    script: {gripper: {close: false}}
robots:
  # the Panda's finger pads are short capsules at its fingertips: a top grasp above the cap's
  # centre (objects.CAP_GRIP_Z) dropped the 0.5 kg bottle in 19 of 20 scripted pick-and-places
  # at 8 mm, 2 of 10 at 4 mm; at the centre 10/10
  panda:
    objects:
      bottle: {params: {cap_grip_z: 0.0}}
