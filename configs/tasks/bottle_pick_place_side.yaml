# Base skill: pick the open bottle (no cap, beans inside) up with a side grasp (gripper
# horizontal) and place it beside the bowl (see bottle_pick_place_top.yaml). Open here and capped
# in the top-grasp demos: the bottle is seen both ways before acquisition, as pour (open) and
# twist (capped) find it; held upright, the beans stay in.
name: bottle_pick_place_side
instruction: pick up the open yellow bottle from the side and place it beside the bowl
kind: base
objects:
  bottle:
    builder: bottle
    params: {cap: false, beans: 12}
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
  - label: move gripper to the side of the bowl
    dominant_axis: xy
    done: {near_xy: {site: bowl, offset: [-0.115, 0], tol: 0.03, min_z: 0.09}}  # what success allows
    script: {move_to: {site: bowl, offset: [-0.115, 0, 0]}}
  - label: lower gripper
    dominant_axis: z
    direction: -1
    done: {object_below: {object: bottle, height: 0.007}}  # set down, whatever the grasp height
    script: {lower_to: {z: 0.043}}
  - label: open gripper
    gripper_event: open
    done: {gripper_open: {}}
    script: {gripper: {close: false}}
robots:
  # a level hand pointing +x this near the base runs the Panda's joints 4 and 6 into their limits:
  # on the arm the side grasp comes in from -y, the hand pointing +y (fingers closing along x).
  # Its fingers then open towards the bowl, so it grasps the bottle higher up, at 0.55 of its
  # height (the gripper's grasp until the eleventh 2026-12-25 session; at the gripper's 0.4, 8 of
  # 10 scripted demos failed, the +x finger touching the bowl on 4 of 4 probed), and sets it down
  # 3 mm higher: the +x finger then clears the rim (at 5.8 cm it caught on it in 1 of 50 seeds)
  panda: &arm
    objects:
      bottle: {params: {side_grip: 0.55}}
    plan:
      move gripper to the side of the bottle:
        script: {reach: {approach: [0, -0.08, 0.02], yaw: 1.5708}}
      lower gripper: {script: {lower_to: {z: 0.061}}}
  xarm7: *arm  # the same base position, the same reach problem
