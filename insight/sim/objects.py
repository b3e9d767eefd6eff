"""A small library of object builders: each returns an MJCF fragment for one named object.

A task YAML names a builder and its parameters; the builder emits bodies whose root is named
after the object, a site with the object's name at the root (what predicates and scripts point
at), and any contact pairs that must be excluded because the parts are joined by a joint.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np


@dataclass
class ObjectPart:
    xml: str
    excludes: list[tuple[str, str]] = field(default_factory=list)
    free: bool = True  # the root body has a free joint (placed through qpos, not body_pos)
    rest_z: float = 0.0  # height of the root above the table when resting upright
    sites: dict[str, str] = field(default_factory=dict)  # role -> site name


def _f(v) -> str:
    return " ".join(f"{float(x):.5g}" for x in np.atleast_1d(v))


def block(name: str, half: float = 0.02, mass: float = 0.05, rgba=(0.85, 0.2, 0.2, 1),
          peg_radius: float = 0.008, peg_half: float = 0.006) -> ObjectPart:
    """A cube with a cylindrical peg on its local +z face (a one-stud Lego-like block)."""
    xml = f"""
<body name="{name}" pos="0 0 {half}">
  <freejoint name="{name}_free"/>
  <geom name="{name}_geom" type="box" size="{half} {half} {half}" mass="{mass}" rgba="{_f(rgba)}"
        friction="1 0.02 0.001"/>
  <geom name="{name}_peg" type="cylinder" size="{peg_radius} {peg_half}" pos="0 0 {half + peg_half}"
        mass="{mass * 0.05}" rgba="0.95 0.85 0.1 1"/>
  <site name="{name}" size="0.004" rgba="0 0 0 0"/>
</body>"""
    return ObjectPart(xml=xml, rest_z=half, sites={"grasp": name})


def target(name: str, radius: float = 0.03, rgba=(0.2, 0.8, 0.3, 0.6)) -> ObjectPart:
    """A flat visual marker on the table (no collisions): where something should go."""
    xml = f"""
<body name="{name}" pos="0 0 0.0005">
  <geom name="{name}_geom" type="cylinder" size="{radius} 0.0005" rgba="{_f(rgba)}"
        contype="0" conaffinity="0"/>
  <site name="{name}" size="0.004" rgba="0 0 0 0"/>
</body>"""
    return ObjectPart(xml=xml, free=False, rest_z=0.0005)


def drawer(name: str, width: float = 0.2, depth: float = 0.16, height: float = 0.1,
           travel: float = 0.14, standoff: float = 0.06, handle_z: float = 0.05) -> ObjectPart:
    """A cabinet whose drawer slides out along -y (its joint `<name>_slide`, 0 = closed).

    The handle is a bar along x standing `standoff` off the drawer front, so a top-down gripper
    can put one finger on each side of it.
    """
    w, d, h, t = width / 2, depth / 2, height / 2, 0.005
    dw, dd, dh = w - 2 * t, d - t, h - 2 * t
    hy = -d - standoff
    xml = f"""
<body name="{name}" pos="0 0 0">
  <site name="{name}" size="0.004" rgba="0 0 0 0"/>
  <geom name="{name}_top" type="box" size="{w} {d} {t}" pos="0 0 {height - t}" rgba="0.55 0.4 0.3 1"/>
  <geom name="{name}_bottom" type="box" size="{w} {d} {t}" pos="0 0 {t}" rgba="0.55 0.4 0.3 1"/>
  <geom name="{name}_back" type="box" size="{w} {t} {h}" pos="0 {d - t} {h}" rgba="0.55 0.4 0.3 1"/>
  <geom name="{name}_left" type="box" size="{t} {d} {h}" pos="{-w + t} 0 {h}" rgba="0.55 0.4 0.3 1"/>
  <geom name="{name}_right" type="box" size="{t} {d} {h}" pos="{w - t} 0 {h}" rgba="0.55 0.4 0.3 1"/>
  <body name="{name}_drawer" pos="0 0 {h}">
    <joint name="{name}_slide" type="slide" axis="0 -1 0" range="0 {travel}" damping="3"
           frictionloss="0.3" armature="0.05"/>
    <geom name="{name}_front" type="box" size="{w - t} {t} {h - t}" pos="0 {-d + t} 0" mass="0.2"
          rgba="0.75 0.6 0.45 1"/>
    <geom name="{name}_dbottom" type="box" size="{dw} {dd} {t}" pos="0 0 {-dh}" mass="0.05" rgba="0.7 0.55 0.4 1"/>
    <geom name="{name}_dback" type="box" size="{dw} {t} {dh * 0.6}" pos="0 {dd - t} {-dh * 0.4}" mass="0.02"
          rgba="0.7 0.55 0.4 1"/>
    <geom name="{name}_post_l" type="box" size="0.005 {standoff / 2} 0.005" pos="-0.05 {-d - standoff / 2} {handle_z - h}"
          mass="0.01" rgba="0.3 0.3 0.3 1"/>
    <geom name="{name}_post_r" type="box" size="0.005 {standoff / 2} 0.005" pos="0.05 {-d - standoff / 2} {handle_z - h}"
          mass="0.01" rgba="0.3 0.3 0.3 1"/>
    <geom name="{name}_bar" type="box" size="0.06 0.006 0.006" pos="0 {hy} {handle_z - h}" mass="0.01"
          rgba="0.2 0.2 0.2 1" friction="1.5 0.02 0.001"/>
    <site name="{name}_handle" pos="0 {hy} {handle_z - h}" size="0.004" rgba="0 0 0 0"/>
  </body>
</body>"""
    return ObjectPart(xml=xml, excludes=[(name, f"{name}_drawer")], free=False,
                      sites={"handle": f"{name}_handle"})


BUILDERS: dict[str, Callable[..., ObjectPart]] = {
    "block": block,
    "target": target,
    "drawer": drawer,
}
