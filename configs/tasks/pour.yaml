# Acquisition task: pour the beans from the (uncapped) bottle into the bowl. New primitives:
# tilting forward and back as the paper does it, a pitch about the gripper's local y (dry, the
# line through the fingertips). Side grasp: gripper level, pointing +x, fingers closing along
# world y. The bottle is carried to the side of the bowl, 11.5 cm to its -x (its base then clears
# the bowl's wall, so "lower gripper" sets it on the table as in bottle_pick_place_side), and dry
# swings its mouth over the bowl in the world x-z plane; the beans roll out and fly into it.
# drz (the approach axis) is kept for spinning in place (twist). Without a tilt nothing pours:
# putting the bottle down beside the bowl leaves the beans in it.
# The true tilt is 120 deg. The paper's 110 deg pours as well (105 to 150 deg did on 10 seeds of
# 10, 100 deg on 7, 95 deg on none), but at 110 the last beans land just after the step ends,
# so the step's own done check reads false there; from 120 deg they are in before it is over.
name: pour
instruction: pour the beans from the yellow bottle into the bowl
kind: acquisition
objects:
  bottle:
    builder: bottle
    params: {cap: false, beans: 12}
    # within the base demos' ranges (bottle x -0.12..0.02, bowl x 0.02..0.15): at -0.15..-0.02 and
    # 0.0..0.15, 2 of the pour policy's 3 failures on 25 seeds (ac0f8c7) were bottles 2-3 cm past
    # any demo's, whose side approach stalled or ran to the step limit
    place: {x: [-0.12, -0.02], y: [-0.12, 0.0]}
  bowl:
    builder: bowl
    place: {x: [0.02, 0.15], y: [-0.12, 0.1], min_dist: {bottle: 0.15}}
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
  - label: move gripper to the side of the bowl  # known from the bottle pick-and-place demos
    dominant_axis: xy
    done: {near_xy: {site: bowl, offset: [-0.115, 0], tol: 0.02, min_z: 0.1}}
    script: {move_to: {site: bowl, offset: [-0.115, 0, 0], z: 0.13}}
  - label: tilt bottle forward to pour
    dominant_axis: rxy
    done: {fraction_in: {prefix: bottle_bean, site: bowl, radius: 0.07, max_z: 0.045, min_fraction: 0.6}}
    gap: {tilt_toward: {object: bottle, site: bowl, angle: 2.1, about: dry}}
  - label: tilt bottle back upright
    dominant_axis: rxy
    done: {axis_up: {object: bottle, max_deg: 15}}
    gap: {rotate_upright: {object: bottle, about: dry}}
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
  # on the arm the side grasp comes in from -y, the hand pointing +y (fingers closing along x)
  # and the tilts are a roll about the approach axis (drz, now world y), which swings the mouth
  # towards +x, over the bowl, as dry does for the gripper's grasp
  # (it grasps the bottle higher up, as in bottle_pick_place_side.yaml)
  panda: &arm
    objects:
      bottle: {params: {side_grip: 0.55}}
    plan:
      move gripper to the side of the bottle:
        script: {reach: {approach: [0, -0.08, 0.02], yaw: 1.5708}}
      tilt bottle forward to pour: {gap: {tilt_toward: {about: drz}}}
      tilt bottle back upright: {gap: {rotate_upright: {about: drz}}}
      lower gripper: {script: {lower_to: {z: 0.058}}}
  xarm7: *arm  # the same base position, the same reach problem
