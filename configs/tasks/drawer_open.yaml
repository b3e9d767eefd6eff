# Base skill: grasp the drawer handle from above and pull the drawer open (-y). The cabinet stands
# anywhere over 19 cm along y: a policy trained from scratch on 64x64 frames only goes where it saw
# handles, and with the 5 cm range it had, it reached for a closed drawer's handle on an open one.
name: drawer_open
instruction: open the drawer
kind: base
objects:
  cabinet:
    builder: drawer
    place: {x: [-0.1, 0.1], y: [-0.02, 0.17]}
success: {joint_above: {joint: cabinet_slide, value: 0.1}}
plan:
  - label: move gripper to the drawer handle
    dominant_axis: xy
    done: {near: {site: cabinet_handle, tol: 0.01}}
    script: {reach: {site: cabinet_handle}}
  - label: close gripper
    gripper_event: close
    done: {gripper_closed: {}}
    script: {gripper: {close: true}}
  - label: pull the drawer open
    dominant_axis: xy
    direction: -1
    done: {joint_above: {joint: cabinet_slide, value: 0.1}}
    script: {move: {delta: [0, -0.125, 0]}}
