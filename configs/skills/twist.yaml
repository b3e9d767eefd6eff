# Twisting a bottle cap open, from bottle pick-and-place demos (top and side grasps; paper,
# sec. 4.3): one drz gap ("twist open the cap").
name: twist
task: twist
base_tasks: [bottle_pick_place_top, bottle_pick_place_side]
base_dataset: bottle_pick_place-primitives
target_successes: 20
max_trials: 40
eval_episodes: 25
# Failure-aware proposals (beyond the paper): rejected attempts at the twist feed its next
# proposal, so an axis read as the wrong motion loses weight and a twist that fell short is
# answered further. Same base (e62afba's), fallible `sim`: 30 trials to 20 accepted (33 without).
failure_aware: true
