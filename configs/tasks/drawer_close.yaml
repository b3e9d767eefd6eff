# Acquisition task: the drawer starts open; the new primitive is a single +y push.
name: drawer_close
instruction: close the drawer
kind: acquisition
objects:
  cabinet:
    builder: drawer
    place: {x: [-0.1, 0.1], y: [0.12, 0.17]}
joints:
  cabinet_slide: [0.1, 0.14]
success: {joint_below: {joint: cabinet_slide, value: 0.01}}
plan:
  - label: move gripper to the drawer handle
    dominant_axis: xy
    done: {near: {site: cabinet_handle, tol: 0.01}}
    script: {reach: {site: cabinet_handle}}
  - label: push the drawer closed
    dominant_axis: xy
    direction: 1
    done: {joint_below: {joint: cabinet_slide, value: 0.01}}
    # extra: the approach ends with the bar between the open fingers, so the front finger meets it
    # ~3 cm into the push; 4 cm more than the drawer's travel closes it by contact, not by coasting
    # (at 1.5 cm, 1 of 8 pushes left the drawer 0.7 cm open, and the learned push stopped earlier still).
    gap: {joint_travel: {joint: cabinet_slide, to: 0.0, axis: dy, scale: -1.0, extra: 0.04}}
