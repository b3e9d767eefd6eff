# Composition (paper, fig. 5): twist then pour with the primitives acquired by `twist` and then
# `pour` (whose policy knows both); no new acquisition, only evaluation of the composed plan.
name: twist_then_pour
task: twist_then_pour
base_tasks: [bottle_pick_place_top, bottle_pick_place_side]
base_dataset: pour-train
base_checkpoint: pour-policy
acquire: false
eval_episodes: 25
