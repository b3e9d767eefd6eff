# Acquisition task: the block lies on its side and must end peg-up. Its only new primitive is a
# single rotation about the gripper's closing axis (dry); the rest is pick-and-place.
name: flip
instruction: flip the red block so that its peg faces up
kind: acquisition
objects:
  block:
    builder: block
    place: {x: [-0.12, 0.12], y: [-0.12, 0.05], yaw: [-3.14159, 3.14159], side: true}
success:
  all:
    - axis_up: {object: block, axis: [0, 0, 1], max_deg: 20}
    - resting: {object: block}
plan:
  - label: move gripper to the block
    dominant_axis: xy
    done: {near: {site: block, tol: 0.01}}
    script: {reach: {site: block, align: block}}
  - label: close gripper
    gripper_event: close
    done: {gripper_closed: {}}
    script: {gripper: {close: true}}
  - label: lift upward
    dominant_axis: z
    direction: 1
    done: {lifted: {object: block, height: 0.05}}
    script: {move: {delta: [0, 0, 0.1]}}
  - label: rotate the block upright
    dominant_axis: rxy
    done: {axis_up: {object: block, axis: [0, 0, 1], max_deg: 15}}
    gap: {rotate_upright: {object: block, about: dry}}
  - label: lower gripper
    dominant_axis: z
    direction: -1
    # the block within 2 cm of the table (a short drop on release is harmless): a standing brick
    # held at its middle keeps the hand above the pick-and-place check's 3 cm
    done: {not: {lifted: {object: block, height: 0.02}}}
    script: {lower_to: {z: 0.024}}
  - label: open gripper
    gripper_event: open
    done: {gripper_open: {}}
    script: {gripper: {close: false}}
robots:
  # the rotation upright ends with the hand level, pointing along the peg. The Panda, standing at
  # x = -0.5, cannot point the hand level towards +x this near its base (joint 4 at its limit, the
  # hand 40-70 deg off the target) and points it towards -x 20-30 deg off in some seeds; pointing
  # along +-y it ends within 1 deg. So on the arm the peg points within 35 deg of +y or -y.
  panda: &arm
    objects:
      block: {place: {yaw: [[0.96, 2.18], [-2.18, -0.96]]}}
  xarm7: *arm  # the same base position, the same reach problem
