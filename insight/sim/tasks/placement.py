"""Randomized object placement at reset, from each object's `place` ranges."""

from __future__ import annotations

import math

import numpy as np

from insight import rotations

MAX_TRIES = 200


def place_objects(env, rng: np.random.Generator) -> None:
    """Sample every object's pose in YAML order, rejecting samples closer than `min_dist`."""
    placed: dict[str, np.ndarray] = {}
    m, d = env.model, env.data
    for name, cfg in env.task.objects.items():
        p = cfg.place
        for _ in range(MAX_TRIES):
            xy = np.array([rng.uniform(*p.x), rng.uniform(*p.y)])
            if all(
                np.linalg.norm(xy - placed[o][:2]) >= r
                for o, r in p.min_dist.items()
                if o in placed
            ):
                break
        else:
            raise ValueError(
                f"task {env.task.name!r}: cannot place {name!r} with min_dist {p.min_dist}"
            )
        yaw = _uniform(rng, p.yaw)
        quat = rotations.quat_from_rotvec([0.0, 0.0, yaw])
        if p.side:  # local +z onto world +x first, then yaw about world z
            quat = rotations.quat_mul(quat, rotations.quat_from_rotvec([0.0, math.pi / 2, 0.0]))
        z = env.parts[name].rest_height(p.side) if p.z is None else p.z
        pos = np.array([xy[0], xy[1], z])
        placed[name] = pos
        if env.parts[name].free:
            _set_free(m, d, name, pos, quat)
        else:
            b = m.body(name).id
            m.body_pos[b] = pos
            m.body_quat[b] = quat
        rot = rotations.quat_to_mat(quat)
        for body, offset in env.parts[name].followers.items():
            _set_free(m, d, body, pos + rot @ np.asarray(offset), quat)


def _uniform(
    rng: np.random.Generator, ranges: tuple[float, float] | list[tuple[float, float]]
) -> float:
    """Uniform over one (lo, hi) range, or over the union of a list of them."""
    if not isinstance(ranges, list):
        return float(rng.uniform(*ranges))
    lengths = [hi - lo for lo, hi in ranges]
    u = float(rng.uniform(0.0, sum(lengths)))
    for (lo, _), n in zip(ranges, lengths, strict=True):
        if u <= n:
            return lo + u
        u -= n
    return ranges[-1][1]


def _set_free(m, d, body: str, pos: np.ndarray, quat: np.ndarray) -> None:
    adr = m.joint(f"{body}_free").qposadr[0]
    d.qpos[adr : adr + 3] = pos
    d.qpos[adr + 3 : adr + 7] = quat
