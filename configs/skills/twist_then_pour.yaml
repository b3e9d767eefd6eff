# Composition (paper, fig. 5): twist then pour with the primitives acquired by `twist` and
# `pour`; no new acquisition, only evaluation of the composed plan.
name: twist_then_pour
task: twist_then_pour
base_tasks: [bottle_pick_place]
acquire: false
eval_episodes: 25
