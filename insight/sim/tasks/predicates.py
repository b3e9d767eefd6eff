"""Privileged predicates over the sim state: success checks and "is this primitive done".

A predicate spec is `{name: {params}}`, or a combinator `{all: [...]}` / `{any: [...]}` /
`{not: spec}`. Every predicate reads only the simulator, never a policy's observation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from insight import rotations
from insight.sim.scene import HOME_POS, HOME_QUAT
from insight.sim.tasks.calls import split_call


def near(env, site: str, offset=(0.0, 0.0, 0.0), tol: float = 0.01) -> bool:
    """The tool centre point is within `tol` of a site (plus a world-frame offset)."""
    return bool(
        np.linalg.norm(env.tcp_pose()[0] - (env.site_pos(site) + np.asarray(offset))) <= tol
    )


def near_xy(
    env, site: str, tol: float = 0.02, min_z: float | None = None, offset=(0.0, 0.0)
) -> bool:
    """The tcp is over a site in xy, plus a world-frame xy `offset` (beside a bowl, say), and,
    if given, at least `min_z` above the table."""
    tcp = env.tcp_pose()[0]
    ok = np.linalg.norm(tcp[:2] - env.site_pos(site)[:2] - np.asarray(offset, float)[:2]) <= tol
    return bool(ok and (min_z is None or tcp[2] >= min_z))


# fingers at least this far shut (0 open, 1 touching) count as closed: a grasp of the bottle's cap
# (7.2 cm) or body (6.8) of the 8 cm opening stops them 14-20% shut; fingers still at rest are not
MIN_CLOSED_STATE = 0.1


def gripper_closed(env, min_state: float = MIN_CLOSED_STATE, min_command: float = 0.9) -> bool:
    """Fingers have been commanded (at least `min_command`) shut and stopped, on an object or on
    each other. A learned policy's gripper command is continuous: 0.97 is a close command."""
    commanded = env.gripper_command >= min_command - 1e-9
    return bool(commanded and env.gripper_state() >= min_state and env.finger_speed() < 0.01)


def gripper_open(env, max_closure: float = 0.2) -> bool:
    """Fingers commanded open and there: both at most `max_closure` (0.2 = a 6.4 cm gap, wider than
    any object here). A learned policy's command is continuous: 0.15 is an open command (the flip
    policy's "open gripper" ended at 0.14-0.16 with the brick released; a 0.1 bound scored it
    failed)."""
    return env.gripper_command <= max_closure and env.gripper_state() <= max_closure


def grasped(env, object: str) -> bool:
    return {"finger_l", "finger_r"} <= env.touching(object)


def lifted(env, object: str, height: float = 0.05) -> bool:
    """The object is at least `height` above its resting height (and so off the table)."""
    return bool(env.body_pose(object)[0][2] - env.rest_height(object) >= height)


def tcp_above(env, z: float) -> bool:
    return bool(env.tcp_pose()[0][2] >= z)


def tcp_below(env, z: float) -> bool:
    return bool(env.tcp_pose()[0][2] <= z)


def object_at(env, object: str, target: str, tol: float = 0.03, offset=(0.0, 0.0)) -> bool:
    """The object is within `tol` of a site in xy, plus a world-frame xy `offset` (beside a
    bowl, say)."""
    where = env.site_pos(target)[:2] + np.asarray(offset, float)[:2]
    return bool(np.linalg.norm(env.body_pose(object)[0][:2] - where) <= tol)


def resting(env, object: str, tol: float = 0.01) -> bool:
    """Down on the table (within `tol` of its resting height) and not held by the fingers."""
    low = env.body_pose(object)[0][2] - env.rest_height(object) <= tol
    return bool(low and not grasped(env, object))


def axis_up(env, object: str, axis=(0.0, 0.0, 1.0), max_deg: float = 20.0) -> bool:
    """An object's local axis points up within `max_deg` (e.g. a block's peg)."""
    world = rotations.quat_to_mat(env.body_pose(object)[1]) @ np.asarray(axis, float)
    return bool(world[2] >= np.cos(np.radians(max_deg)))


def joint_above(env, joint: str, value: float) -> bool:
    return env.joint_q(joint) >= value


def joint_below(env, joint: str, value: float) -> bool:
    return env.joint_q(joint) <= value


EDGES = {"+x": (0, 1), "-x": (0, -1), "+y": (1, 1), "-y": (1, -1)}


def _table_top(env) -> tuple[np.ndarray, np.ndarray, float]:
    """The table's top face: xy lower corner, xy upper corner, height (from the scene's `table`
    box)."""
    g = env.model.geom("table").id
    centre, half = env.data.geom_xpos[g], env.model.geom_size[g]
    return centre[:2] - half[:2], centre[:2] + half[:2], float(centre[2] + half[2])


def off_table(env, object: str, margin: float = 0.0) -> bool:
    """The object's centre is more than `margin` outside the table top's footprint (it fell off)."""
    lo, hi, _ = _table_top(env)
    xy = env.body_pose(object)[0][:2]
    return bool(np.any(xy < lo - margin) or np.any(xy > hi + margin))


def beyond_edge(env, object: str, edge: str, margin: float = 0.0) -> bool:
    """The object's centre is more than `margin` past one table edge (`+x`, `-x`, `+y`, `-y`);
    a negative margin means within that distance of the edge (pushed to it)."""
    if edge not in EDGES:
        raise ValueError(f"edge must be one of {', '.join(EDGES)}, got {edge!r}")
    axis, sign = EDGES[edge]
    lo, hi, _ = _table_top(env)
    past = (
        (env.body_pose(object)[0][axis] - hi[axis])
        if sign > 0
        else (lo[axis] - env.body_pose(object)[0][axis])
    )
    return bool(past > margin)


def object_below(env, object: str, height: float) -> bool:
    """The object's centre is lower than `height` above the table top (negative: under it)."""
    return bool(env.body_pose(object)[0][2] - _table_top(env)[2] < height)


def _bodies(env, prefix: str) -> list[str]:
    names = [env.model.body(i).name for i in range(env.model.nbody)]
    found = [n for n in names if n.startswith(prefix)]
    if not found:
        raise ValueError(f"no bodies named {prefix}*")
    return found


def bodies_in(env, prefix: str, site: str, radius: float, max_z: float) -> list[bool]:
    """Per body named `prefix*`: whether it lies within `radius` (xy) of a site and below
    `max_z` (a bean in the bowl)."""
    c = env.site_pos(site)
    return [
        bool(
            np.linalg.norm(env.body_pose(b)[0][:2] - c[:2]) <= radius
            and env.body_pose(b)[0][2] <= max_z
        )
        for b in _bodies(env, prefix)
    ]


def fraction_in(
    env, prefix: str, site: str, radius: float, max_z: float, min_fraction: float = 0.6
) -> bool:
    """At least `min_fraction` of the bodies named `prefix*` lie within `radius` (xy) of a site
    and below `max_z` (e.g. beans in the bowl)."""
    return float(np.mean(bodies_in(env, prefix, site, radius, max_z))) >= min_fraction


def fraction_off(
    env, prefix: str, site: str, half_x: float, half_y: float, min_fraction: float = 0.8
) -> bool:
    """At least `min_fraction` of the bodies `prefix*` are outside a rectangle around a site
    (debris swept off a panel)."""
    c = env.site_pos(site)
    off = [
        abs(p[0] - c[0]) > half_x or abs(p[1] - c[1]) > half_y
        for p in (env.body_pose(b)[0] for b in _bodies(env, prefix))
    ]
    return float(np.mean(off)) >= min_fraction


def count_above(env, prefix: str, z: float, min_count: int = 1) -> bool:
    """At least `min_count` bodies named `prefix*` are higher than `z` (rocks scooped up)."""
    return sum(env.body_pose(b)[0][2] > z for b in _bodies(env, prefix)) >= min_count


def at_home(env, tol: float = 0.01, max_deg: float = 3.0) -> bool:
    """The hand is back at the home pose (within `tol` and `max_deg`) with the fingers open."""
    pos, quat = env.tcp_pose()
    turn = np.linalg.norm(
        rotations.rotvec_from_quat(rotations.quat_mul(rotations.quat_conj(quat), HOME_QUAT))
    )
    return bool(
        np.linalg.norm(pos - HOME_POS) <= tol and np.degrees(turn) <= max_deg and gripper_open(env)
    )


def unlocked(env, equality: str) -> bool:
    """A cap's thread weld has let go."""
    return not bool(env.data.eq_active[env.model.equality(equality).id])


PREDICATES: dict[str, Callable[..., bool]] = {
    f.__name__: f
    for f in (
        near,
        near_xy,
        gripper_closed,
        gripper_open,
        grasped,
        lifted,
        tcp_above,
        tcp_below,
        object_at,
        resting,
        axis_up,
        joint_above,
        joint_below,
        off_table,
        beyond_edge,
        object_below,
        fraction_in,
        fraction_off,
        count_above,
        at_home,
        unlocked,
    )
}
_COMBINATORS = ("all", "any", "not")


def check_predicate(spec: Any) -> None:
    """Validate a spec's names and nesting (parameters are checked when evaluated)."""
    name, params = split_call(spec, {**PREDICATES, **dict.fromkeys(_COMBINATORS)}, "predicate")
    if name in ("all", "any"):
        if not isinstance(params, list) or not params:
            raise ValueError(f"predicate {name!r} takes a non-empty list")
        for p in params:
            check_predicate(p)
    elif name == "not":
        check_predicate(params)


def evaluate(spec: dict, env) -> bool:
    name, params = split_call(spec, {**PREDICATES, **dict.fromkeys(_COMBINATORS)}, "predicate")
    if name == "all":
        return all(evaluate(p, env) for p in params)
    if name == "any":
        return any(evaluate(p, env) for p in params)
    if name == "not":
        return not evaluate(params, env)
    try:
        return bool(PREDICATES[name](env, **params))
    except TypeError as e:
        raise ValueError(f"predicate {name!r}: bad parameters {params}: {e}") from None
