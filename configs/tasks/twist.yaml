# Acquisition task: twist the cap off the bottle. New primitive: one rotation about the
# gripper's own z axis (drz); unscrewing is counter-clockwise seen from above, i.e. -drz.
name: twist
instruction: twist open the cap of the yellow bottle
kind: acquisition
objects:
  bottle:
    builder: bottle
    params: {unlock_angle: 1.3}
    place: {x: [-0.12, 0.02], y: [-0.12, 0.08], yaw: [-3.14159, 3.14159]}
  bowl:  # on the table as in the bottle demos and the pour (not used here)
    builder: bowl
    place: {x: [0.02, 0.15], y: [-0.12, 0.1], min_dist: {bottle: 0.15}}
success:
  all:
    - unlocked: {equality: bottle_cap_weld}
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
  - label: twist open the cap
    dominant_axis: rz
    direction: -1
    done: {unlocked: {equality: bottle_cap_weld}}
    gap: {joint_travel: {joint: bottle_thread, to: 1.3, axis: drz, scale: -1.0, extra: 0.35}}
  - label: lift upward
    dominant_axis: z
    direction: 1
    done: {lifted: {object: bottle_cap, height: 0.04}}
    script: {move: {delta: [0, 0, 0.06]}}
  - label: open gripper
    gripper_event: open
    done: {gripper_open: {}}
    script: {gripper: {close: false}}
robots:
  # the Panda grips the cap at its centre (see bottle_pick_place_top.yaml)
  panda:
    objects:
      bottle: {params: {cap_grip_z: 0.0}}
