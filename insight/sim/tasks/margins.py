"""How far the sim state is from a predicate's threshold, for the fallible sim VLM's judgements.

`margin(spec, env)` mirrors `predicates.evaluate`: positive when the predicate holds, negative
when not. Distances, angles and joint positions are measured in units of the predicate's own
tolerance, scaled so that the ideal state (zero distance, an upright axis, a shut drawer) is
`IDEAL` units from the threshold and a state one tolerance beyond it is `-IDEAL`: a task sets its
tolerances where a difference starts to matter, which is also where it starts to be visible.
Gripper closures count in steps of 0.1, fractions in 0.1, bodies one each. A VLM judging a state
many units from the threshold is rarely wrong; at the threshold it guesses. Predicates with no
continuous quantity (contacts, a cap's weld) are +-inf: only the base error rates apply.
Combinators follow fuzzy logic: `all` = min, `any` = max, `not` = negation.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, SupportsFloat

import numpy as np

from insight import rotations
from insight.sim.scene import HOME_POS, HOME_QUAT
from insight.sim.tasks import predicates as P
from insight.sim.tasks.calls import split_call

IDEAL = 3.0
CLOSURE = 0.1
FRACTION = 0.1


def _slack(slack: SupportsFloat, tolerance: SupportsFloat) -> float:
    """`slack` (how far inside the threshold) in units where one `tolerance` is IDEAL."""
    return IDEAL * float(slack) / max(abs(float(tolerance)), 1e-3)


def _sure(value: bool) -> float:
    return math.inf if value else -math.inf


def near(env, site: str, offset=(0.0, 0.0, 0.0), tol: float = 0.01) -> float:
    d = np.linalg.norm(env.tcp_pose()[0] - (env.site_pos(site) + np.asarray(offset)))
    return _slack(tol - d, tol)


def near_xy(
    env, site: str, tol: float = 0.02, min_z: float | None = None, offset=(0.0, 0.0)
) -> float:
    tcp = env.tcp_pose()[0]
    d = np.linalg.norm(tcp[:2] - env.site_pos(site)[:2] - np.asarray(offset, float)[:2])
    m = _slack(tol - d, tol)
    return m if min_z is None else min(m, _slack(tcp[2] - min_z, min_z))


def gripper_closed(env, min_state: float = P.MIN_CLOSED_STATE, min_command: float = 0.9) -> float:
    commanded = env.gripper_command >= min_command - 1e-9
    return min(
        _sure(commanded and env.finger_speed() < 0.01), (env.gripper_state() - min_state) / CLOSURE
    )


def gripper_open(env, max_closure: float = 0.2) -> float:
    return min(max_closure - env.gripper_command, max_closure - env.gripper_state()) / CLOSURE


def lifted(env, object: str, height: float = 0.05) -> float:
    return _slack(env.body_pose(object)[0][2] - env.rest_height(object) - height, height)


def tcp_above(env, z: float) -> float:
    return _slack(env.tcp_pose()[0][2] - z, z)


def tcp_below(env, z: float) -> float:
    return _slack(z - env.tcp_pose()[0][2], z)


def object_at(env, object: str, target: str, tol: float = 0.03, offset=(0.0, 0.0)) -> float:
    where = env.site_pos(target)[:2] + np.asarray(offset, float)[:2]
    return _slack(tol - np.linalg.norm(env.body_pose(object)[0][:2] - where), tol)


def resting(env, object: str, tol: float = 0.01) -> float:
    low = _slack(tol - (env.body_pose(object)[0][2] - env.rest_height(object)), tol)
    return min(low, _sure(not P.grasped(env, object)))


def axis_up(env, object: str, axis=(0.0, 0.0, 1.0), max_deg: float = 20.0) -> float:
    world = rotations.quat_to_mat(env.body_pose(object)[1]) @ np.asarray(axis, float)
    angle = math.degrees(math.acos(float(np.clip(world[2], -1.0, 1.0))))
    return _slack(max_deg - angle, max_deg)


def joint_above(env, joint: str, value: float) -> float:
    return _slack(env.joint_q(joint) - value, value)


def joint_below(env, joint: str, value: float) -> float:
    return _slack(value - env.joint_q(joint), value)


def fraction_in(
    env, prefix: str, site: str, radius: float, max_z: float, min_fraction: float = 0.6
) -> float:
    inside = P.bodies_in(env, prefix, site, radius, max_z)
    return (float(np.mean(inside)) - min_fraction) / FRACTION


def fraction_off(
    env, prefix: str, site: str, half_x: float, half_y: float, min_fraction: float = 0.8
) -> float:
    c = env.site_pos(site)
    off = [
        abs(p[0] - c[0]) > half_x or abs(p[1] - c[1]) > half_y
        for p in (env.body_pose(b)[0] for b in P._bodies(env, prefix))
    ]
    return (float(np.mean(off)) - min_fraction) / FRACTION


def count_above(env, prefix: str, z: float, min_count: int = 1) -> float:
    return sum(env.body_pose(b)[0][2] > z for b in P._bodies(env, prefix)) - min_count + 0.5


def at_home(env, tol: float = 0.01, max_deg: float = 3.0) -> float:
    pos, quat = env.tcp_pose()
    turn = np.linalg.norm(
        rotations.rotvec_from_quat(rotations.quat_mul(rotations.quat_conj(quat), HOME_QUAT))
    )
    return min(
        _slack(tol - np.linalg.norm(pos - HOME_POS), tol),
        _slack(max_deg - math.degrees(turn), max_deg),
        gripper_open(env),
    )


MARGINS: dict[str, Callable[..., float]] = {
    f.__name__: f
    for f in (
        near,
        near_xy,
        gripper_closed,
        gripper_open,
        lifted,
        tcp_above,
        tcp_below,
        object_at,
        resting,
        axis_up,
        joint_above,
        joint_below,
        fraction_in,
        fraction_off,
        count_above,
        at_home,
    )
}


def margin(spec: Any, env) -> float:
    """Signed distance of the state from `spec`'s threshold, in perceptual units."""
    name, params = split_call(
        spec, {**P.PREDICATES, "all": None, "any": None, "not": None}, "predicate"
    )
    if name == "all":
        return min(margin(p, env) for p in params)
    if name == "any":
        return max(margin(p, env) for p in params)
    if name == "not":
        return -margin(params, env)
    if name not in MARGINS:  # no continuous quantity (contacts, welds)
        return _sure(P.evaluate(spec, env))
    try:
        return float(MARGINS[name](env, **params))
    except TypeError as e:
        raise ValueError(f"predicate {name!r}: bad parameters {params}: {e}") from None
