# The default offline VLM: answers from the simulator's state, then errs the way a hosted VLM
# does (insight/vlm/config.py SimErrorModel). It never looks at the images it is sent. Every
# figure below is a modelling choice anchored where a source exists:
# - the paper (InSight, sec. 4): drawer close kept 70 of 82 acquisition episodes with incorrect
#   axis selection the dominant failure (so axis errors <= 12/82 = 15%); block flip kept 246 of
#   479 attempts (51%), its failures mixing policy and proposal errors;
# - quantitative spatial reasoning is where VLMs are weakest: metric distances and sizes from one
#   image are coarse (Q-Spatial Bench, Liao et al. 2024, arXiv:2409.09788; SPHERE, Zhang et al.
#   2024, arXiv:2412.12693, on distance and proximity), and models answer in round numbers
#   (the paper's logged proposals: 150 deg, 110 deg);
# - success detection is reliable on clear outcomes and unreliable on borderline ones, so the
#   judgement error rises to a coin flip at the predicate's threshold (boundary_width margin
#   units: the ideal state is 3 units inside the threshold, one tolerance beyond it 3 outside;
#   insight/sim/tasks/margins.py);
# - segmentation (align_frames over subsampled caption lines, then refine_boundary over a short
#   full-rate window per boundary): foundation models decomposing simulated robot trajectories
#   into timed sub-tasks reach about 90% temporal similarity with the ground truth (Salfity et
#   al. 2024, arXiv:2403.17238), i.e. roughly one boundary in ten misplaced; video-only VLM
#   subtask segmentation is far worse, but these requests carry per-frame motion captions. The
#   coarse pass alone puts about 85% of boundaries within +-3 frames at these rates; the refinement
#   sees one change in a dozen frames and errs less.
type: sim
sim:
  seed: 0
  plan_reword_rate: 0.05   # one known label reworded in 5% of plans (repaired or mapped back)
  plan_drop_rate: 0.02     # a step left out in 2% of plans (validation cannot see it; the demo
                           # grammar check, checks_plans, re-asks where a demonstrated pair breaks)
  plan_merge_rate: 0.03    # two steps merged into one label in 3% (rejected, re-asked)
  wrong_axis_rate: 0.10    # the paper's dominant drawer failure; below its 15% ceiling
  sign_flip_rate: 0.05
  magnitude_noise: 0.10    # relative: a 90 deg turn is estimated within about +-9 deg (1 std)
  translation_noise_m: 0.01  # 1 cm std on the perceived distance (coarse metric estimates)
  rotation_noise_deg: 10.0   # 10 deg std on the perceived angle
  round_m: 0.01            # answers in whole centimetres
  round_deg: 5.0           # and in multiples of 5 degrees
  already_complete_false_positive_rate: 0.02
  already_complete_false_negative_rate: 0.20
  failure_memory: 0.7      # used only with failure-aware proposals (skill `failure_aware: true`)
  failure_step: 0.2        # with them, an attempt that fell short is answered 20% further (a
                           # modelling choice: no source reports how far a model goes past one)
  oracle_false_positive_rate: 0.05
  oracle_false_negative_rate: 0.05
  done_false_positive_rate: 0.05
  done_false_negative_rate: 0.05
  boundary_width: 1.0
  align_offset_rate: 0.20    # a boundary a few lines off: a velocity ramp is ambiguous for frames
  align_offset_frames: 2.0   # std in frame lines (2 lines = 4 frames = 0.2 s at subsample 2, 20 Hz)
  align_wrong_change_rate: 0.05  # 1 in 20 at another motion change (a pause, a diagonal's turn)
  refine_offset_rate: 0.10   # half as often in the local window, and by a frame or two
  refine_offset_frames: 1.0
  refine_wrong_change_rate: 0.02  # another change in the window (a tag flicker, a gripper event)
completion:
  consecutive: 3
  check_every: 5
  warmup_steps: 10
