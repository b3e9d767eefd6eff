# Composition (paper, fig. 5): twist then pour with the primitives acquired by `twist` and then
# `pour` (whose policy knows both); no new acquisition, only evaluation of the composed plan.
name: twist_then_pour
task: twist_then_pour
base_tasks: [bottle_pick_place_top, bottle_pick_place_side]
base_dataset: pour-train
base_checkpoint: pour-policy
acquire: false
eval_episodes: 25
# The OOD approaches (to the bottle's side, to the bowl's side) run with the VLM completion check,
# and learned progress ends them only when the check agrees (beyond the paper, whose check only
# ends a primitive early): the twist policy's side approach read "done" 1-3 cm short of the
# bottle. Same pour checkpoint (61ef025, 25 held-out seeds, fallible `sim`): learned
# termination 15/25, with the paper's early-ending check 13/25, with the confirming check 20/25.
completion_check:
  labels: ["move gripper to the side of"]
  confirms_progress: true
# the pour's tilts end at their median turn, as in `pour`; the twist at its farthest
median_gaps: ["tilt bottle"]
