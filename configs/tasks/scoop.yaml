# Base skill: scoop rocks out of a bin (lower the open gripper among them, close, lift).
name: scoop
instruction: scoop the rocks out of the bin
kind: base
objects:
  bin:
    builder: bin
    place: {x: [-0.12, 0.12], y: [-0.1, 0.1]}
success: {count_above: {prefix: bin_rock, z: 0.06, min_count: 1}}
# the goal is rocks held out of the bin: the retreat home keeps the hand closed on them (released,
# they fall back and the trial that scooped them scores a failure)
release_at_home: false
plan:
  - label: move gripper above the rocks
    dominant_axis: xy
    done: {near_xy: {site: bin, tol: 0.015, min_z: 0.08}}
    script: {reach: {site: bin, offset: [0, 0, 0.1], approach: [0, 0, 0]}}
  - label: lower gripper
    dominant_axis: z
    direction: -1
    done: {tcp_below: {z: 0.025}}
    script: {lower_to: {z: 0.017, grip: 0.0}}
  # rocks jam the fingers anywhere from 2.5% to 54% shut
  - label: scoop the rocks
    gripper_event: close
    done: {gripper_closed: {min_state: 0.02}}
    script: {gripper: {close: true}}
  - label: lift upward
    dominant_axis: z
    direction: 1
    done: {count_above: {prefix: bin_rock, z: 0.06, min_count: 1}}
    script: {move: {delta: [0, 0, 0.1]}}
robots:
  # the Panda's finger pads are rounded (capsules, the lowest at the tcp): closed with the tcp at
  # 1.7 cm they press on the rocks above their middle and lost them on the lift in 8 of 50 seeds;
  # 4 mm lower they close across the rocks' middle
  panda:
    plan:
      lower gripper: {script: {lower_to: {z: 0.013}}}
