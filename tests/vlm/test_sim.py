"""The offline grounded `sim` backend: plans from task structure, answers from predicates,
and an error model whose measured rates match the configured ones."""

from __future__ import annotations

import math
import statistics

import numpy as np
import pytest
import yaml

from insight.config import CONFIG_ROOT, load_preset, load_yaml
from insight.schemas import HOME_STEP, GapAttempt, GapMotion, GapProposal, PrimitiveSpec, TaskSpec
from insight.vlm import VLMError, make_vlm

S = PrimitiveSpec
BASE = TaskSpec(
    name="bottle_pick_place",
    instruction="put the bottle next to the bowl",
    plan=[
        S(label="move gripper to the bottle", dominant_axis="xy"),
        S(label="close gripper", gripper_event="close"),
        S(label="lift upward", dominant_axis="z", direction=1),
        S(label="move gripper to the bowl", dominant_axis="xy"),
        S(label="lower gripper", dominant_axis="z", direction=-1),
        S(label="open gripper", gripper_event="open"),
    ],
)
POUR = TaskSpec(
    name="pour",
    instruction="pour the beans into the bowl",
    plan=[
        S(label="move gripper to the bottle", dominant_axis="xy", note="side grasp"),
        S(label="close gripper", gripper_event="close"),
        S(label="lift upward", dominant_axis="z", direction=1),
        S(label="move gripper to the bowl", dominant_axis="xy"),
        S(label="tilt bottle forward to pour", dominant_axis="rxy"),
        S(label="tilt bottle back upright", dominant_axis="rxy"),
        S(label="lower gripper", dominant_axis="z", direction=-1),
        S(label="open gripper", gripper_event="open"),
    ],
)
SPECS = {s.instruction: s for s in (BASE, POUR)}


class Grounding:
    """A GroundingSource with settable truth (the sim env's privileged interface)."""

    def __init__(self, spec: TaskSpec, motion: GapMotion) -> None:
        self.spec, self.motion = spec, motion
        self.success = False
        self.done: set[str] = set()
        self.margin = math.inf  # distance from the thresholds (inf: clear-cut)

    def task_spec(self) -> TaskSpec:
        return self.spec

    def is_success(self) -> bool:
        return self.success

    def is_primitive_done(self, label: str) -> bool:
        return label in self.done

    def gap_motion(self, label: str) -> GapMotion:
        return self.motion

    def success_margin(self) -> float:
        return self.margin

    def primitive_margin(self, label: str) -> float:
        return self.margin


def _sim(**sim):
    return make_vlm({"type": "sim", "sim": sim}, task_lookup=SPECS.get)


def test_plan_gaps_are_the_steps_missing_from_the_vocabulary():
    vlm = _sim()
    plan = vlm.plan(POUR.instruction, BASE.labels())
    assert plan.primitive_sequence == POUR.labels()
    assert plan.skill_gaps == ["tilt bottle forward to pour", "tilt bottle back upright"]
    assert plan.requires_new_primitive and plan.step_notes[0] == "side grasp"
    grown = BASE.labels() + plan.skill_gaps  # once acquired, the same task has no gaps
    assert vlm.plan(POUR.instruction, grown).skill_gaps == []
    assert vlm.segment_plan(BASE.instruction, []).skill_gaps == list(dict.fromkeys(BASE.labels()))
    assert vlm.plan(BASE.instruction, BASE.labels()).requires_new_primitive is False


def test_unknown_instruction_and_missing_env_are_clear_errors():
    vlm = _sim()
    with pytest.raises(VLMError, match="no known task"):
        vlm.plan("juggle three eggs", BASE.labels())
    with pytest.raises(VLMError, match="GroundingSource") as e:
        vlm.oracle("pour", None, None)
    assert e.value.role == "oracle"


SKILLS = sorted((CONFIG_ROOT / "skills").glob("*.yaml"))


@pytest.mark.skipif(not SKILLS, reason="no configs/skills/*.yaml (acquisition task pairs) yet")
@pytest.mark.parametrize("skill_file", SKILLS, ids=[p.stem for p in SKILLS])
def test_every_acquisition_task_gets_its_gaps(skill_file):
    """Vocabulary = the skill's base tasks' labels. Gaps are the task's labels outside it, in
    plan order, and they include every step the task file gives a ground-truth `gap:` motion."""
    registry = pytest.importorskip(
        "insight.sim.tasks.registry", reason="sim task registry not written yet"
    )
    skill = load_preset("skills", str(skill_file))
    names = [skill["task"], *skill.get("base_tasks", [])]
    missing = [n for n in names if not (CONFIG_ROOT / "tasks" / f"{n}.yaml").is_file()]
    if missing:
        pytest.skip(f"{', '.join(f'configs/tasks/{n}.yaml' for n in missing)} not written yet")
    task = load_yaml(CONFIG_ROOT / "tasks" / f"{skill['task']}.yaml")
    labels = [step["label"] for step in task["plan"]]
    base = {lab for n in skill["base_tasks"] for lab in registry.load_task_spec(n).labels()}
    plan = make_vlm({"type": "sim"}).plan(task["instruction"], sorted(base))
    assert plan.primitive_sequence == labels
    assert plan.skill_gaps == list(
        dict.fromkeys(lab for lab in labels if lab not in base and lab != HOME_STEP)
    )
    defined = [step["label"] for step in task["plan"] if step.get("gap")]
    assert defined and set(defined) <= set(plan.skill_gaps)
    extra = [g for g in plan.skill_gaps if g not in defined]
    assert not extra, (
        f"{skill['task']}: {extra} are outside the {skill['base_tasks']} vocabulary "
        "but have no gap motion; the flywheel cannot execute them"
    )


def test_flip_against_the_real_sim_env():
    registry = pytest.importorskip("insight.sim.tasks.registry", reason="sim not written yet")
    if not (CONFIG_ROOT / "tasks" / "flip.yaml").is_file():
        pytest.skip("configs/tasks/flip.yaml not written yet")
    env = registry.make_env("flip")
    obs = env.reset(seed=0)
    vlm = make_vlm({"type": "sim"}, grounding=env)
    plan = vlm.plan(env.task_spec().instruction, registry.load_task_spec("pick_place").labels())
    gap = vlm.propose_gap(plan.skill_gaps[0], obs.images)
    truth = env.gap_motion(plan.skill_gaps[0])
    assert gap.axis == truth.axis and math.isclose(gap.magnitude, truth.magnitude, rel_tol=1e-9)
    assert (
        vlm.oracle(env.task_spec().instruction, None, None).completed is env.is_success() is False
    )


def _frame(i: int) -> np.ndarray:
    """A distinct tiny image per call: the sim backend draws its errors per request (images
    included)."""
    return np.frombuffer(i.to_bytes(12, "little"), np.uint8).reshape(2, 2, 3)


def _frames(i: int) -> tuple[np.ndarray, np.ndarray]:
    return _frame(i), _frame(i)


def test_error_model_off_is_exact():
    env = Grounding(POUR, GapMotion(axis="dry", magnitude=math.radians(110)))
    vlm = make_vlm({"type": "sim"}, grounding=env)
    gaps = [vlm.propose_gap("tilt bottle forward to pour", _frames(i)) for i in range(200)]
    assert {(g.axis, round(g.signed_magnitude_deg, 9)) for g in gaps} == {("dry", 110.0)}
    env.done.add("tilt bottle forward to pour")
    assert vlm.propose_gap("tilt bottle forward to pour", (None, None)).already_complete


def _rate(hits: list[bool]) -> float:
    return sum(hits) / len(hits)


def _close(measured: float, p: float, n: int) -> bool:
    return abs(measured - p) <= 4 * math.sqrt(p * (1 - p) / n) + 1e-9


def test_error_model_rates_match_configuration():
    cfg = dict(
        seed=7,
        wrong_axis_rate=0.2,
        sign_flip_rate=0.1,
        magnitude_noise=0.1,
        already_complete_false_positive_rate=0.05,
        already_complete_false_negative_rate=0.4,
        oracle_false_positive_rate=0.1,
        oracle_false_negative_rate=0.25,
        done_false_positive_rate=0.05,
        done_false_negative_rate=0.3,
    )
    env = Grounding(POUR, GapMotion(axis="dy", magnitude=0.1))
    vlm = make_vlm({"type": "sim", "sim": cfg}, grounding=env)
    n = 2000
    replies = [vlm.propose_gap("slide", _frames(i)) for i in range(n)]
    assert _close(_rate([g.already_complete for g in replies]), 0.05, n)
    gaps = [g for g in replies if not g.already_complete]
    m = len(gaps)
    assert _close(_rate([g.axis != "dy" for g in gaps]), 0.2, m)
    assert {g.axis for g in gaps if g.axis != "dy"} <= {"dx", "dz"}  # same kind of motion
    assert _close(_rate([g.signed_magnitude_m < 0 for g in gaps]), 0.1, m)
    rel = [abs(g.signed_magnitude_m) / 0.1 - 1 for g in gaps]
    assert abs(statistics.mean(rel)) < 4 * 0.1 / math.sqrt(m)
    assert abs(statistics.stdev(rel) - 0.1) < 0.01
    env.done.add("slide")
    assert _close(
        _rate([not vlm.propose_gap("slide", _frames(i)).already_complete for i in range(n)]), 0.4, n
    )

    for truth, attr, p in [
        (False, "oracle_false_positive_rate", 0.1),
        (True, "oracle_false_negative_rate", 0.25),
    ]:
        env.success = truth
        said = [vlm.oracle("pour", _frame(i), _frame(i)).completed for i in range(n)]
        assert _close(_rate([s != truth for s in said]), p, n), attr
    for truth, p in [(False, 0.05), (True, 0.3)]:
        env.done = {"lift upward"} if truth else set()
        said = [vlm.primitive_done("lift upward", *_frames(i)).done for i in range(n)]
        assert _close(_rate([s != truth for s in said]), p, n)


def test_judgements_err_more_near_the_threshold():
    """Far from the threshold only the base rate applies; at it, a coin flip."""
    env = Grounding(POUR, GapMotion(axis="dy", magnitude=0.1))
    vlm = make_vlm(
        {
            "type": "sim",
            "sim": {
                "oracle_false_negative_rate": 0.05,
                "oracle_false_positive_rate": 0.05,
                "boundary_width": 1.0,
            },
        },
        grounding=env,
    )
    n = 2000
    env.success = True
    for margin, p in [(50.0, 0.05), (1.0, 0.05 + 0.45 * math.exp(-1.0)), (0.0, 0.5)]:
        env.margin = margin
        said = [vlm.oracle("pour", _frame(i), _frame(i)).completed for i in range(n)]
        assert _close(_rate([not s for s in said]), p, n), margin


def test_answers_are_rounded_like_a_model_and_seeded_per_request():
    env = Grounding(POUR, GapMotion(axis="dry", magnitude=math.radians(93.7)))
    cfg = {"type": "sim", "sim": {"seed": 3, "rotation_noise_deg": 8.0, "round_deg": 5.0}}
    vlm = make_vlm(cfg, grounding=env)
    degs = [vlm.propose_gap("tilt", _frames(i)).signed_magnitude_deg for i in range(300)]
    assert all(d % 5 == 0 for d in degs) and len(set(degs)) > 3
    again = make_vlm(cfg, grounding=env)  # another process asking the same: the same answers
    assert [again.propose_gap("tilt", _frames(i)).signed_magnitude_deg for i in range(300)] == degs
    assert vlm.propose_gap("tilt", _frames(0)).signed_magnitude_deg == degs[0]  # temperature 0
    other = make_vlm({**cfg, "sim": {**cfg["sim"], "seed": 4}}, grounding=env)
    assert [other.propose_gap("tilt", _frames(i)).signed_magnitude_deg for i in range(300)] != degs


def test_error_model_is_clipped_to_bounds():
    env = Grounding(POUR, GapMotion(axis="drz", magnitude=math.radians(260)))
    vlm = make_vlm({"type": "sim", "sim": {"seed": 3, "magnitude_noise": 0.5}}, grounding=env)
    degs = [vlm.propose_gap("twist", _frames(i)).signed_magnitude_deg for i in range(50)]
    assert max(abs(d) for d in degs) == 270.0  # noise pushed some past the bound: clipped


def test_chained_gap_keeps_the_previous_axis():
    env = Grounding(POUR, GapMotion(axis="dry", magnitude=-1.0))
    vlm = make_vlm({"type": "sim", "sim": {"wrong_axis_rate": 0.5}}, grounding=env)
    prev = GapProposal(axis="drx", signed_magnitude_deg=100.0)  # the first of the pair went wrong
    assert {vlm.propose_gap("tilt back", _frames(i), prev).axis for i in range(50)} == {"drx"}
    assert len({vlm.propose_gap("tilt back", _frames(i)).axis for i in range(50)}) > 1


def test_failure_aware_proposals_avoid_an_axis_that_failed():
    env = Grounding(POUR, GapMotion(axis="dry", magnitude=1.5))
    vlm = make_vlm(
        {"type": "sim", "sim": {"wrong_axis_rate": 0.5, "failure_memory": 1.0}}, grounding=env
    )
    failed = [
        GapAttempt(
            axis="drx",
            signed_magnitude_deg=90.0,
            looked_done=False,
            oracle_reasoning="still on its side",
        )
    ]
    plain = [vlm.propose_gap("rotate", _frames(i)).axis for i in range(400)]
    aware = [vlm.propose_gap("rotate", _frames(i), failed=failed).axis for i in range(400)]
    # read as the wrong motion (weight 0) except when the cause is misread (wrong_axis_rate)
    assert _rate([a == "drx" for a in aware]) < 0.7 * _rate([a == "drx" for a in plain])
    assert _rate([a == "dry" for a in aware]) > _rate([a == "dry" for a in plain])
    fell_short = [GapAttempt(axis="dry", signed_magnitude_deg=40.0, looked_done=False)]
    vlm = make_vlm(
        {"type": "sim", "sim": {"wrong_axis_rate": 0.1, "failure_memory": 1.0}}, grounding=env
    )
    kept = [vlm.propose_gap("rotate", _frames(i), failed=fell_short).axis for i in range(400)]
    assert _rate([a == "dry" for a in kept]) > 0.75  # too small, not wrong: 0.9 x 0.9 + 0.1 x 0
    worked = [
        GapAttempt(
            axis="dry", signed_magnitude_deg=90.0, looked_done=True, oracle_reasoning="not released"
        )
    ]
    vlm = make_vlm(
        {"type": "sim", "sim": {"wrong_axis_rate": 0.5, "failure_memory": 0.7}}, grounding=env
    )
    kept = [vlm.propose_gap("rotate", _frames(i), failed=worked).axis for i in range(400)]
    assert _rate([a == "dry" for a in kept]) > 0.7  # 0.5 weight x 3.3 against 0.25 + 0.25: 0.77


def test_failure_aware_proposals_go_past_an_attempt_that_fell_short():
    env = Grounding(POUR, GapMotion(axis="dry", magnitude=math.radians(-110)))
    rates = {"rotation_noise_deg": 10.0, "magnitude_noise": 0.1, "round_deg": 5.0}
    vlm = make_vlm(
        {"type": "sim", "sim": {**rates, "failure_memory": 1.0, "failure_step": 0.2}},
        grounding=env,
    )
    short = GapAttempt(axis="dry", signed_magnitude_deg=-100.0, looked_done=False)
    plain = [vlm.propose_gap("tilt", _frames(i)).signed_magnitude_deg for i in range(200)]
    aware = [
        vlm.propose_gap("tilt", _frames(i), failed=[short]).signed_magnitude_deg for i in range(200)
    ]
    assert _rate([d >= -100.0 for d in plain]) > 0.15  # the plain model falls short often
    assert max(aware) <= -105.0  # its own larger answer, or 20% past the -100: -120
    assert _rate([a == -120.0 for a in aware]) > _rate([p == -120.0 for p in plain]) + 0.1
    other_axis = GapAttempt(axis="drx", signed_magnitude_deg=-100.0, looked_done=False)
    looked_done = GapAttempt(axis="dry", signed_magnitude_deg=-100.0, looked_done=True)
    for attempt in (other_axis, looked_done):  # say nothing about this axis's amount
        got = [
            vlm.propose_gap("tilt", _frames(i), failed=[attempt]).signed_magnitude_deg
            for i in range(200)
        ]
        assert _rate([d >= -100.0 for d in got]) > 0.15


def test_plan_errors_are_mapped_back_or_re_asked_never_a_known_step_as_a_gap():
    vocab = BASE.labels()
    gaps = ["tilt bottle forward to pour", "tilt bottle back upright"]
    for rates in ({"plan_reword_rate": 1.0}, {"plan_merge_rate": 0.5}, {"plan_drop_rate": 1.0}):
        vlm = make_vlm({"type": "sim", "sim": rates}, task_lookup=SPECS.get)
        plans, failures = [], 0
        for i in range(200):
            try:
                plans.append(vlm.plan(POUR.instruction, vocab, [_frame(i)]))
            except VLMError as e:
                assert "after 2 repair attempts" in str(e)
                failures += 1
        for plan in plans:
            assert set(plan.skill_gaps) <= set(gaps), (rates, plan.skill_gaps)
            assert all(step in vocab or step in gaps for step in plan.primitive_sequence), plan
        if "plan_drop_rate" in rates:
            assert (
                all(len(p.primitive_sequence) == len(POUR.plan) - 1 for p in plans)
                and failures == 0
            )
        elif "plan_merge_rate" in rates:
            # rejected and re-asked twice, each re-ask merged again half the time: 1 in 8 fail
            assert 0.05 * 200 < failures < 0.25 * 200
            assert all(p.primitive_sequence == POUR.labels() for p in plans)
        else:
            # half are cosmetic (mapped back, also when listed as a gap), half synonyms (re-asked)
            assert len(plans) > 0.6 * 200 and failures > 0
            assert all(len(p.primitive_sequence) == len(POUR.plan) for p in plans)


def test_max_repairs_sets_how_often_a_rejected_plan_is_asked_again():
    vocab = BASE.labels()
    for repairs, lo, hi in ((0, 0.4, 0.6), (1, 0.15, 0.35)):
        vlm = make_vlm(
            {"type": "sim", "sim": {"plan_merge_rate": 0.5}, "retry": {"max_repairs": repairs}},
            task_lookup=SPECS.get,
        )
        failures = 0
        for i in range(200):
            try:
                vlm.plan(POUR.instruction, vocab, [_frame(i)])
            except VLMError as e:
                assert "no repair attempt" in str(e) if repairs == 0 else "one repair" in str(e)
                failures += 1
        assert lo * 200 < failures < hi * 200, (repairs, failures)


def test_plan_error_rates_match_configuration():
    vlm = make_vlm({"type": "sim", "sim": {"plan_drop_rate": 0.1}}, task_lookup=SPECS.get)
    n = 1000
    short = [
        len(vlm.plan(POUR.instruction, BASE.labels(), [_frame(i)]).primitive_sequence)
        < len(POUR.plan)
        for i in range(n)
    ]
    assert _close(_rate(short), 0.1, n)


@pytest.mark.parametrize(
    "bad",
    [
        {"wrong_axis_rate": 1.5},
        {"oracle_false_positive_rate": -0.1},
        {"wrong_axes": 0.1},
        {"align_offset_rate": 1.2},
        {"refine_wrong_change_rate": -0.05},
        {"align_offset_frames": -1.0},
        {"refine_offset": 0.1},
    ],
)
def test_a_bad_error_model_is_a_one_line_error(tmp_path, bad):
    from insight.config import PresetError
    from insight.vlm import load_vlm_preset

    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"type": "sim", "sim": bad}))
    with pytest.raises(PresetError) as e:
        load_vlm_preset(str(path))
    msg = str(e.value)
    assert "\n" not in msg and "sim." + next(iter(bad)) in msg and str(path) in msg


def _caption(i: int, dom: str, grip: str = "") -> str:
    """Same shape as insight.segmentation.captions.format_caption."""
    g = f" | gripper={grip}" if grip else ""
    return (
        f"Frame {i} | EE x=+0.100 y=+0.000 z=+0.100 rx=+3.14 ry=+0.00 rz=+0.00 | d dx=+0.000 "
        f"dy=+0.000 dz=+0.000 |dxy|=0.000 |dz|=0.000 |drxy|=0.00 |drz|=0.00 dom={dom}{g}"
    )


def test_align_frames_recovers_phase_boundaries_from_motion_tags():
    phases = [("xy", 10), ("idle", 3), ("+z", 8), ("xy", 10), ("-z", 6), ("idle", 3)]
    caps, starts = [], []
    for k, (dom, n) in enumerate(phases):
        starts.append(len(caps))
        grip = {1: "close", 5: "open"}.get(k, "")
        caps += [_caption(len(caps) + j, dom, grip if j == 0 else "") for j in range(n)]
    vlm = make_vlm({"type": "sim"}, task_lookup=SPECS.get)
    vlm.segment_plan(BASE.instruction, [])  # the plan the demo is aligned to
    out = vlm.align_frames(BASE.labels(), caps)
    assert out.boundaries == starts[1:]
    assert out.segments(len(caps))[2] == (starts[2], starts[3])
    window = caps[16:26]  # around the lift -> transport boundary (frame 21)
    ref = vlm.refine_boundary("lift upward", "move gripper to the bowl", window, first_index=16)
    assert ref.frame == 21


def _moving(
    i: int, dom: str, dxy: float = 0.0, dz: float = 0.0, drxy: float = 0.0, grip: str = ""
) -> str:
    g = f" | gripper={grip}" if grip else ""
    return (
        f"Frame {i} | EE x=+0.100 y=+0.000 z=+0.100 rx=+3.14 ry=+0.00 rz=+0.00 | d dx={dxy:+.3f} "
        f"dy=+0.000 dz={dz:+.3f} |dxy|={dxy:.3f} |dz|={abs(dz):.3f} |drxy|={drxy:.2f} |drz|=0.00 "
        f"dom={dom}{g}"
    )


def test_align_frames_reads_mixed_motion_as_a_careful_reader():
    """A diagonal approach tagged -z is the approach, not the gripper step after it; a descent
    that mixes xy in is still the approach, not the lowering; wrist jitter while the gripper
    closes stays in the gripper step; a transition frame belongs to its gripper step."""
    caps = [_moving(i, "-z", dxy=0.004, dz=-0.012) for i in range(8)]  # diagonal approach
    caps += [_moving(8 + i, "-z", dz=-0.012) for i in range(4)]  # straight down: still the approach
    caps += [_moving(12, "idle", grip="close")] + [
        _moving(13 + i, "rxy", drxy=0.05) for i in range(3)
    ]
    caps += [
        _moving(16 + i, "+z", dz=0.012, drxy=0.05 * (i % 2)) for i in range(6)
    ]  # lift, jittering
    caps += [_moving(22 + i, "xy", dxy=0.01) for i in range(6)]
    caps += [_moving(28 + i, "rxy", dz=-0.01, drxy=0.05) for i in range(5)]  # a descent tagged rxy
    caps += [_moving(33 + i, "rxy", drxy=0.05) for i in range(2)] + [
        _moving(35, "idle", grip="open")
    ]
    caps += [_moving(36 + i, "idle") for i in range(3)]
    vlm = make_vlm({"type": "sim"}, task_lookup=SPECS.get)
    vlm.segment_plan(BASE.instruction, [])
    assert vlm.align_frames(BASE.labels(), caps).boundaries == [12, 16, 22, 28, 35]


def _pausing_demo(i: int) -> tuple[list[str], list[int]]:
    """BASE's six steps as caption lines, the approach pausing halfway (two motion changes inside
    it, lines 8 and 11); `i` changes a pose digit only, so each request is asked anew."""
    steps = [
        [("xy", 8), ("idle", 3), ("xy", 8)],
        [("idle", 4)],
        [("+z", 10)],
        [("xy", 12)],
        [("-z", 10)],
        [("idle", 4)],
    ]
    caps, starts = [], []
    for k, step in enumerate(steps):
        starts.append(len(caps))
        for dom, n in step:
            for _ in range(n):
                first = len(caps) == starts[-1]
                grip = {1: "close", 5: "open"}.get(k, "") if first else ""
                caps.append(_caption(len(caps), dom, grip))
    caps[0] = caps[0].replace("x=+0.100", f"x={i / 1e4:+.4f}", 1)
    return caps, starts[1:]


def test_segmentation_errors_match_configuration():
    """align_frames: a boundary a few lines off (offset rate, std) or at another motion change of
    its two steps (the approach's pause); refine_boundary the same inside its window."""
    rates = dict(
        seed=5,
        align_offset_rate=0.3,
        align_offset_frames=2.0,
        align_wrong_change_rate=0.1,
        refine_offset_rate=0.2,
        refine_offset_frames=1.0,
        refine_wrong_change_rate=0.1,
    )
    vlm = make_vlm({"type": "sim", "sim": rates}, task_lookup=SPECS.get)
    vlm.segment_plan(BASE.instruction, [])
    exact = _pausing_demo(0)[1]
    assert exact == [19, 23, 33, 45, 55]
    n = 1500
    said = np.array(
        [vlm.align_frames(BASE.labels(), _pausing_demo(i)[0]).boundaries for i in range(n)]
    )
    into_pause = np.isin(said[:, 0], [8, 11])  # the approach's own motion changes
    assert _close(_rate(into_pause), 0.1, n)
    assert _close(_rate((said[:, 0] != 19) & ~into_pause), 0.3, n)
    off = said[:, 2] - exact[2]  # lift -> transport: no other change between its neighbours
    assert _close(_rate(off != 0), 0.3, n)
    rms = math.sqrt(float((off[off != 0] ** 2).mean()))
    assert 2.0 <= rms <= 2.5  # std 2 lines, rounded to whole lines and never 0: about 2.07
    assert (np.diff(said, axis=1) > 0).all() and said.min() >= 1

    frames, (before, after) = [], BASE.labels()[:2]
    for i in range(n):  # lines 6..22: approach (its pause ends at 11) and the close at 19
        caps = _pausing_demo(0)[0][6:23]
        caps[0] = caps[0].replace("x=+0.100", f"x={i / 1e4:+.4f}", 1)
        frames.append(vlm.refine_boundary(before, after, caps, first_index=6).frame)
    frames = np.array(frames)
    wrong = np.isin(frames, [8, 11])
    assert _close(_rate(wrong), 0.1, n)
    assert _close(_rate((frames != 19) & ~wrong), 0.2, n)
    assert np.abs(frames[~wrong] - 19).max() <= 5 and frames.min() >= 7 and frames.max() <= 22


def test_segmentation_roles_are_exact_without_the_error_model():
    vlm = make_vlm({"type": "sim"}, task_lookup=SPECS.get)
    vlm.segment_plan(BASE.instruction, [])
    for i in range(50):
        caps, starts = _pausing_demo(i)
        assert vlm.align_frames(BASE.labels(), caps).boundaries == starts
        window = caps[6:23]
        assert vlm.refine_boundary(*BASE.labels()[:2], window, first_index=6).frame == 19


def test_latency_is_simulated_and_ledgered():
    env = Grounding(POUR, GapMotion(axis="dz", magnitude=-0.05))
    vlm = make_vlm({"type": "sim", "sim": {"latency_s": 0.05}}, grounding=env)
    vlm.primitive_done("lower gripper", None, None)
    (rec,) = vlm.ledger.records
    assert rec.latency_s >= 0.05 and rec.backend == "sim" and rec.ok


def test_presets_load():
    from insight.vlm import load_vlm_preset

    sim, exact, doubled = (load_vlm_preset(n).sim for n in ("sim", "sim_exact", "sim_doubled"))
    assert sim.wrong_axis_rate > 0 and sim.boundary_width > 0 and exact.wrong_axis_rate == 0
    assert doubled.wrong_axis_rate == sim.wrong_axis_rate and doubled.error_scale == 2.0
    assert doubled.rate("wrong_axis_rate") == 2 * sim.rate("wrong_axis_rate")
    assert load_vlm_preset("openai").base_url.startswith("http://127.0.0.1")
