# Acquisition task: sweep the debris off the panel. Shares approach and lowering with scoop (the
# open hand over the rocks, then down among them); the new primitive is one lateral push (dy)
# that carries the row between the open fingers past the panel's edge.
name: sweep
instruction: sweep the debris off the solar panel
kind: acquisition
objects:
  panel:
    builder: panel
    place: {x: [-0.12, 0.12], y: [-0.05, 0.08]}
success: {fraction_off: {prefix: panel_debris, site: panel, half_x: 0.08, half_y: 0.06, min_fraction: 0.8}}
plan:
  - label: move gripper above the rocks
    dominant_axis: xy
    done: {near_xy: {site: panel, tol: 0.02, min_z: 0.06}}
    script: {reach: {site: panel, offset: [0, 0, 0.06], approach: [0, 0, 0]}}
  - label: lower gripper
    dominant_axis: z
    direction: -1
    done: {tcp_below: {z: 0.035}}
    script: {lower_to: {z: 0.029, grip: 0.0}}
  # past the far edge by 7 cm: the trailing finger's inner face, 4 cm behind the tcp, then
  # leaves the rocks it pushes 3 cm beyond the edge
  - label: sweep the debris off the panel
    dominant_axis: xy
    direction: 1
    done: {fraction_off: {prefix: panel_debris, site: panel, half_x: 0.08, half_y: 0.06, min_fraction: 0.8}}
    gap: {translate_past: {site: panel, axis: dy, half_extent: 0.06, extra: 0.07}}
