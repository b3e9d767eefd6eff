# Acquisition task: pour the beans from the (uncapped) bottle into the bowl. New primitives:
# tilting forward and back about the gripper's approach axis (drz) with a side grasp.
name: pour
instruction: pour the beans from the yellow bottle into the bowl
kind: acquisition
objects:
  bottle:
    builder: bottle
    params: {cap: false, beans: 12}
    place: {x: [-0.15, -0.02], y: [-0.12, 0.0]}
  bowl:
    builder: bowl
    place: {x: [0.0, 0.15], y: [-0.12, 0.1], min_dist: {bottle: 0.15}}
success: {fraction_in: {prefix: bottle_bean, site: bowl, radius: 0.07, max_z: 0.045, min_fraction: 0.6}}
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
    done: {near_xy: {site: bowl, tol: 0.06, min_z: 0.1}}
    script: {move_to: {site: bowl, offset: [0, 0.045, 0], z: 0.13}}
  - label: tilt bottle forward to pour
    dominant_axis: rxy
    done: {fraction_in: {prefix: bottle_bean, site: bowl, radius: 0.07, max_z: 0.045, min_fraction: 0.6}}
    gap: {tilt_toward: {object: bottle, site: bowl, angle: 2.4, about: drz}}
  - label: tilt bottle back upright
    dominant_axis: rxy
    done: {axis_up: {object: bottle, max_deg: 15}}
    gap: {rotate_upright: {object: bottle, about: drz}}
  - label: lower gripper
    dominant_axis: z
    direction: -1
    done: {tcp_below: {z: 0.12}}
    script: {lower_to: {z: 0.115}}
  - label: open gripper
    gripper_event: open
    done: {gripper_open: {}}
    script: {gripper: {close: false}}
