# Pouring (paper, sec. 4.3): two chained gaps, tilt forward then tilt back upright (the second
# proposal receives the first one's parameters). Continual learning: it starts from the policy
# and data the `twist` flywheel produced, so run `twist` first.
name: pour
task: pour
base_tasks: [bottle_pick_place_top, bottle_pick_place_side]
base_dataset: twist-train
base_checkpoint: twist-policy
target_successes: 20
max_trials: 40
eval_episodes: 25
# The OOD approaches (to the bottle's side, to the bowl's side) run with the VLM completion check,
# and learned progress ends them only when the check agrees (beyond the paper, whose check only
# ends a primitive early): the twist policy's side approach read "done" 1-3 cm short of the
# bottle. Same pour checkpoint (61ef025, 25 held-out seeds, fallible `sim`): learned
# termination 15/25, with the paper's early-ending check 13/25, with the confirming check 20/25.
# `keeps_checked` (beyond the paper): the accepted trials' approaches that the VLM judged done
# are trained on as well, so the retrained policy learns them from the pour's scenes.
# Failure-aware proposals (`--failure-aware`, beyond the paper) are left off: a tilt that fell
# short (85-100 deg were 9 of pour's 17 rejections at e62afba) is then answered further, and from
# the failure-aware twist's policy pour took 28 trials to 20 accepted (37 without, from e62afba's
# twist), but scored 21/25 end-to-end against 24/25 (one run each at bec2d78).
completion_check:
  labels: ["move gripper to the side of"]
  confirms_progress: true
  keeps_checked: true
# `checked_gaps` (beyond the paper): the oracle sees the beans in the bowl, not the bottle, so
# an accepted trial's "tilt bottle back upright" may have stopped half way or turned the wrong
# way and still been trained on: at e62afba 10 of 20 accepted back tilts left the bottle over
# 15 deg from upright (sim truth), and the learned tilt back stalled at 57-89 deg on 12 held-out
# seeds (failures set the tilted bottle down on the bowl). Its episode is kept only if the VLM
# says the bottle looks upright right after it. The forward tilt is not checked: the oracle's
# beans in the bowl are its effect, and right after a 110-120 deg tilt the last beans are still
# falling (checking it too, 734ada6: 12 of 20 forward tilts left out, 17/25 end-to-end).
checked_gaps: ["tilt bottle back"]
# `median_gaps` (beyond the paper): the learned tilts stop at their accepted trials' median turn
# (forward 122 deg at e6d5761: 20 accepted, 105-145) instead of the farthest (145). Scripted, a
# 143 deg tilt poured on 8 of 10 seeds from the side of the bowl and 7 of 10 from 0.5 cm past it
# (beans fall short), 120 deg on 10 of 10 from 1.5 cm short to 1.5 cm past
# (scripts/probe_pour_window.py); a learned carry ends 0.5-1 cm off. e6d5761's pour checkpoint
# (fallible `sim`): farthest 21/25 and 47/50 on fresh seeds, median 22/25 and 48/50.
median_gaps: ["tilt bottle"]
