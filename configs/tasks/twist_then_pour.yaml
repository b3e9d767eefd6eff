# Acquisition task: twist the cap off, then pour the beans into the bowl: the twist plan, a
# "return to home" step, then the pour plan. That step is the robot's own homing routine
# (`RobotEnv.home()`, in trials and in the scripted rollouts alike): no script, no gap motion,
# never run by the policy nor trained on; done when the hand is at the home pose, fingers open.
# The unscrewed cap is carried to the side of the bowl and dropped there before homing: released
# above the bottle it settled back on the rim (scripted, seeds 0-11: in 10 of the 11 that
# uncapped), and the pour policy, which has seen a cap on a bottle only in the top-grasp demos,
# then ran its side approach to the step limit with negative progress (5 of 8 seeds at 3e8a5e1).
# Dropped beside the bowl it lies 8-18 cm from the bottle (the same 11 seeds).
name: twist_then_pour
instruction: unscrew the bottle cap and pour the beans into the bowl
kind: acquisition
objects:
  bottle:
    builder: bottle
    params: {unlock_angle: 1.3, beans: 12}
    # within the base demos' ranges (bottle x -0.12..0.02, bowl x 0.02..0.15): at -0.15..-0.02 and
    # 0.0..0.15, 2 of the pour policy's 3 failures on 25 seeds (ac0f8c7) were bottles 2-3 cm past
    # any demo's, whose side approach stalled or ran to the step limit
    place: {x: [-0.12, -0.02], y: [-0.12, 0.0], yaw: [-3.14159, 3.14159]}
  bowl:
    builder: bowl
    place: {x: [0.02, 0.15], y: [-0.12, 0.1], min_dist: {bottle: 0.15}}
success:
  all:
    - unlocked: {equality: bottle_cap_weld}
    - fraction_in: {prefix: bottle_bean, site: bowl, radius: 0.07, max_z: 0.045, min_fraction: 0.6}
plan:
  - label: move gripper above the bottle cap
    dominant_axis: xy
    done: {near: {site: bottle_cap_grip, tol: 0.01}}
    script: {reach: {site: bottle_cap_grip}}  # see objects.CAP_GRIP_Z
  - label: close gripper
    gripper_event: close
    done: {gripper_closed: {}}
    script: {gripper: {close: true}}
  - label: twist open the cap
    dominant_axis: rz
    direction: -1
    done: {unlocked: {equality: bottle_cap_weld}}
    gap: {joint_travel: {joint: bottle_thread, to: 1.3, axis: drz, scale: -1.0, extra: 0.35}}
  - label: lift upward
    dominant_axis: z
    direction: 1
    # one check for both lifts (checks look a step up by its label): the cap off the bottle, then the bottle
    done: {any: [{lifted: {object: bottle_cap, height: 0.04}}, {lifted: {object: bottle, height: 0.05}}]}
    script: {move: {delta: [0, 0, 0.06]}}
  # set the cap aside (see the header): carried with the top grasp as the capped bottle is in
  # bottle_pick_place_top, dropped beside the bowl
  - label: move gripper to the side of the bowl
    dominant_axis: xy
    done: {near_xy: {site: bowl, offset: [-0.115, 0], tol: 0.02, min_z: 0.1}}
    script: {move_to: {site: bowl, offset: [-0.115, 0, 0]}}
  - label: open gripper
    gripper_event: open
    done: {gripper_open: {}}
    script: {gripper: {close: false}}
  - label: return to home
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
    done: {any: [{lifted: {object: bottle_cap, height: 0.04}}, {lifted: {object: bottle, height: 0.05}}]}
    script: {move: {delta: [0, 0, 0.08]}}
  - label: move gripper to the side of the bowl
    dominant_axis: xy
    done: {near_xy: {site: bowl, offset: [-0.115, 0], tol: 0.02, min_z: 0.1}}
    script: {move_to: {site: bowl, offset: [-0.115, 0, 0], z: 0.13}}  # beside the bowl
  - label: tilt bottle forward to pour
    dominant_axis: rxy
    done: {fraction_in: {prefix: bottle_bean, site: bowl, radius: 0.07, max_z: 0.045, min_fraction: 0.6}}
    gap: {tilt_toward: {object: bottle, site: bowl, angle: 2.1, about: dry}}  # see pour.yaml
  - label: tilt bottle back upright
    dominant_axis: rxy
    done: {axis_up: {object: bottle, max_deg: 15}}
    gap: {rotate_upright: {object: bottle, about: dry}}
  - label: lower gripper
    dominant_axis: z
    direction: -1
    # set down, whatever the grasp height: where the cap was dropped, so it may rest on the cap
    # (scripted: 1.7-1.8 cm up on 3 of 3 seeds)
    done: {object_below: {object: bottle, height: 0.025}}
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
  # (it grasps the bottle higher up, as in bottle_pick_place_side.yaml); the Panda grips the cap
  # at its centre (see bottle_pick_place_top.yaml)
  panda:
    <<: &arm
      plan:
        move gripper to the side of the bottle:
          script: {reach: {approach: [0, -0.08, 0.02], yaw: 1.5708}}
        tilt bottle forward to pour: {gap: {tilt_toward: {about: drz}}}
        tilt bottle back upright: {gap: {rotate_upright: {about: drz}}}
        lower gripper: {script: {lower_to: {z: 0.058}}}
    objects:
      bottle: {params: {cap_grip_z: 0.0, side_grip: 0.55}}
  xarm7:  # the same base position, the same reach problem
    <<: *arm
    objects:
      bottle: {params: {side_grip: 0.55}}
