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
    side_z: float | None = None  # ... when lying on its side (local +z horizontal); None: rest_z
    sites: dict[str, str] = field(default_factory=dict)  # role -> site name
    # free bodies placed with the root: body name -> position in the root frame at reset
    followers: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    # (hinge joint, angle, equality): the equality switches off once the joint passes the angle
    unlocks: list[tuple[str, float, str]] = field(default_factory=list)
    equalities: str = ""  # MJCF <equality> children
    pairs: str = ""  # MJCF <contact><pair> children (explicit contacts with their own friction)

    def rest_height(self, side: bool = False) -> float:
        """Height of the root above the table at rest, upright or lying on its side."""
        return self.side_z if side and self.side_z is not None else self.rest_z


def _f(v) -> str:
    return " ".join(f"{float(x):.5g}" for x in np.atleast_1d(v))


def block(
    name: str,
    half: float = 0.02,
    length: float = 0.052,
    mass: float = 0.05,
    rgba=(0.85, 0.2, 0.2, 1),
    peg_radius: float = 0.008,
    peg_half: float = 0.006,
) -> ObjectPart:
    """A square brick `length` long along local z with a cylindrical peg on its +z end (a Lego-like
    block).

    Why a brick, not a cube: lying on its side, the outline's long axis shows the peg axis. On a
    cube only the peg (about one pixel in a 64x64 wrist view) tells the peg axis from the one 90
    degrees off, and the flip needs the grasp's closing axis across the peg.
    """
    hz = length / 2
    xml = f"""
<body name="{name}" pos="0 0 {hz}">
  <freejoint name="{name}_free"/>
  <geom name="{name}_geom" type="box" size="{half} {half} {hz}" mass="{mass}" rgba="{_f(rgba)}"
        friction="1 0.02 0.001"/>
  <geom name="{name}_peg" type="cylinder" size="{peg_radius} {peg_half}" pos="0 0 {hz + peg_half}"
        mass="{mass * 0.05}" rgba="0.95 0.85 0.1 1"/>
  <site name="{name}" size="0.004" rgba="0 0 0 0"/>
</body>"""
    return ObjectPart(xml=xml, rest_z=hz, side_z=half, sites={"grasp": name})


def target(name: str, radius: float = 0.03, rgba=(0.2, 0.8, 0.3, 0.6)) -> ObjectPart:
    """A flat visual marker on the table (no collisions): where something should go."""
    xml = f"""
<body name="{name}" pos="0 0 0.0005">
  <geom name="{name}_geom" type="cylinder" size="{radius} 0.0005" rgba="{_f(rgba)}"
        contype="0" conaffinity="0"/>
  <site name="{name}" size="0.004" rgba="0 0 0 0"/>
</body>"""
    return ObjectPart(xml=xml, free=False, rest_z=0.0005)


def drawer(
    name: str,
    width: float = 0.2,
    depth: float = 0.16,
    height: float = 0.1,
    travel: float = 0.14,
    standoff: float = 0.06,
    handle_z: float = 0.05,
) -> ObjectPart:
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
  <geom name="{name}_top" type="box" size="{w} {d} {t}" pos="0 0 {height - t}" \
rgba="0.55 0.4 0.3 1"/>
  <geom name="{name}_bottom" type="box" size="{w} {d} {t}" pos="0 0 {t}" rgba="0.55 0.4 0.3 1"/>
  <geom name="{name}_back" type="box" size="{w} {t} {h}" pos="0 {d - t} {h}" \
rgba="0.55 0.4 0.3 1"/>
  <geom name="{name}_left" type="box" size="{t} {d} {h}" pos="{-w + t} 0 {h}" \
rgba="0.55 0.4 0.3 1"/>
  <geom name="{name}_right" type="box" size="{t} {d} {h}" pos="{w - t} 0 {h}" \
rgba="0.55 0.4 0.3 1"/>
  <body name="{name}_drawer" pos="0 0 {h}">
    <joint name="{name}_slide" type="slide" axis="0 -1 0" range="0 {travel}" damping="3"
           frictionloss="0.3" armature="0.05"/>
    <geom name="{name}_front" type="box" size="{w - t} {t} {h - t}" pos="0 {-d + t} 0" mass="0.2"
          rgba="0.75 0.6 0.45 1"/>
    <geom name="{name}_dbottom" type="box" size="{dw} {dd} {t}" pos="0 0 {-dh}" mass="0.05" \
rgba="0.7 0.55 0.4 1"/>
    <geom name="{name}_dback" type="box" size="{dw} {t} {dh * 0.6}" pos="0 {dd - t} {-dh * 0.4}" \
mass="0.02"
          rgba="0.7 0.55 0.4 1"/>
    <geom name="{name}_post_l" type="box" size="0.005 {standoff / 2} 0.005" \
pos="-0.05 {-d - standoff / 2} {handle_z - h}"
          mass="0.01" rgba="0.3 0.3 0.3 1"/>
    <geom name="{name}_post_r" type="box" size="0.005 {standoff / 2} 0.005" \
pos="0.05 {-d - standoff / 2} {handle_z - h}"
          mass="0.01" rgba="0.3 0.3 0.3 1"/>
    <geom name="{name}_bar" type="box" size="0.06 0.006 0.006" pos="0 {hy} {handle_z - h}" \
mass="0.01"
          rgba="0.2 0.2 0.2 1" friction="1.5 0.02 0.001"/>
    <site name="{name}_handle" pos="0 {hy} {handle_z - h}" size="0.004" rgba="0 0 0 0"/>
  </body>
</body>"""
    return ObjectPart(
        xml=xml, excludes=[(name, f"{name}_drawer")], free=False, sites={"handle": f"{name}_handle"}
    )


def _ring(
    prefix: str, radius: float, z0: float, z1: float, wall: float, n: int, rgba, mass: float
) -> str:
    """A polygonal tube of `n` box staves (a cylinder wall that things can sit inside)."""
    half_w = radius * np.tan(np.pi / n) + wall / 2
    geoms = []
    for i in range(n):
        a = 2 * np.pi * i / n
        geoms.append(
            f'<geom name="{prefix}_w{i}" type="box" size="{wall / 2} {half_w:.5f} {(z1 - z0) / 2}" '
            f'pos="{(radius + wall / 2) * np.cos(a):.5f} {(radius + wall / 2) * np.sin(a):.5f} '
            f'{(z0 + z1) / 2}" '
            f'euler="0 0 {a:.5f}" mass="{mass / n:.5g}" rgba="{_f(rgba)}"/>'
        )
    return "\n  ".join(geoms)


def _beans(
    prefix: str, n: int, radius: float, centre_z: float, spread: float, rgba
) -> tuple[str, dict]:
    """`n` small free spheres in a loose column (they settle at reset)."""
    xml, followers = [], {}
    for i in range(n):
        a, layer = 2.4 * i, i // 4
        pos = (
            spread * np.cos(a) * (i % 4 > 0),
            spread * np.sin(a) * (i % 4 > 0),
            centre_z + layer * 2.2 * radius,
        )
        name = f"{prefix}{i}"
        followers[name] = pos
        xml.append(
            f'<body name="{name}" pos="{_f(pos)}"><freejoint name="{name}_free"/>'
            f'<geom name="{name}_geom" type="sphere" size="{radius}" mass="0.002" '
            'friction="0.3 0.005 0.0001" '
            f'rgba="{_f(rgba)}"/></body>'
        )
    return "\n".join(xml), followers


# Where a top grasp holds the cap: 8 mm above its centre (it is 25 mm tall). A scripted twist
# from a grasp with the tool centre point at the cap's centre + dz (8 seeds each) unscrewed 0/8
# at dz = -3 mm and 8/8 from -1.5 to +20 mm (the fingers reach 5 mm past the tcp; lower, the
# bottle turns with the cap); the learned approach ended 4-9 mm below the centre on the 7 of 25
# twist-then-pour seeds whose twist failed, a finger touching the bottle.
CAP_GRIP_Z = 0.008
# Where a side grasp holds the bottle, as a fraction of its height: low, so the mouth stands 6 cm
# above the tool centre point and a pitch about the fingertips' line swings it over the bowl from
# its side (the pour). At 0.55 (the mouth 4.5 cm above), a learned carry ending 1 cm farther out
# than the side of the bowl after a grasp 6 mm behind the bottle's axis left the mouth's lip 11 cm
# from the bowl's centre at the end of the tilt (rim 6.5 cm): the beans fell on the rim, on 3 of
# 25 held-out seeds (README, the eleventh 2026-12-25 session). At 0.4 the lip ends 1.1-1.4 cm
# nearer the bowl from the same hand (scripted oracle, 6 seeds at each of three carry ends:
# scripts/probe_pour_window.py --offsets -0.115 -0.125 -0.13 --tilts 120 [--side-grip 0.55]).
SIDE_GRIP = 0.4


def bottle(
    name: str,
    radius: float = 0.03,
    height: float = 0.1,
    cap: bool = True,
    beans: int = 0,
    unlock_angle: float = 1.5,
    mass: float = 0.5,
    cap_grip_z: float = CAP_GRIP_Z,
    side_grip: float = SIDE_GRIP,
) -> ObjectPart:
    """An open-mouthed bottle (a jar) with an optional screw cap and beans inside.

    The cap is its own free body welded to a `<name>_thread` hinge on the bottle: twisting it
    turns the hinge (with friction), and past `unlock_angle` rad (counter-clockwise seen from
    above) the weld switches off, so the cap lifts away. 0.5 kg, a filled bottle: at 0.25 kg a
    grasp that rose 2-3 mm during the twist carried the bottle off the table (no table contact,
    so nothing held it and it turned with the cap: 4 of the 12 learned twists probed).
    """
    wall = 0.004
    xml = [
        f"""
<body name="{name}" pos="0 0 0">
  <freejoint name="{name}_free"/>
  <site name="{name}" size="0.004" rgba="0 0 0 0"/>
  <site name="{name}_side" pos="0 0 {height * side_grip}" size="0.004" rgba="0 0 0 0"/>
  <!-- condim 4: torsional friction on the table, so a twist of the cap does not spin the
       bottle about its one contact point -->
  <geom name="{name}_base" type="cylinder" size="{radius + wall} {wall}" pos="0 0 {wall}" \
mass="{mass * 0.6}"
        rgba="0.95 0.75 0.1 1" friction="1.5 0.03 0.001" condim="4"/>
  {_ring(name, radius, 2 * wall, height, wall, 12, (0.95, 0.8, 0.2, 1), mass * 0.4)}"""
    ]
    excludes, followers, unlocks, eq, pairs = [], {}, [], "", ""
    sites = {"side": f"{name}_side"}
    cap_z = height + 0.0135
    if cap:
        xml.append(f"""  <body name="{name}_thread" pos="0 0 {cap_z}">
    <joint name="{name}_thread" type="hinge" axis="0 0 1" damping="0.002" frictionloss="0.004" \
armature="0.004"/>
    <geom type="sphere" size="0.002" mass="0.001" contype="0" conaffinity="0" rgba="0 0 0 0"/>
  </body>""")
        followers[f"{name}_cap"] = (0.0, 0.0, cap_z)
        unlocks.append((f"{name}_thread", unlock_angle, f"{name}_cap_weld"))
        eq = (
            f'<weld name="{name}_cap_weld" body1="{name}_thread" body2="{name}_cap" '
            'solref="0.004 1" relpose="0 0 0 1 0 0 0"/>'
        )
        sites["cap"], sites["cap_grip"] = f"{name}_cap", f"{name}_cap_grip"
    xml.append("</body>")
    if cap:
        xml.append(f"""<body name="{name}_cap" pos="0 0 {cap_z}">
  <freejoint name="{name}_cap_free"/>
  <geom name="{name}_cap_geom" type="cylinder" size="{radius + wall + 0.002} 0.0125" mass="0.02"
        rgba="0.2 0.35 0.9 1" friction="1.5 0.03 0.001"/>
  <site name="{name}_cap" size="0.004" rgba="0 0 0 0"/>
  <site name="{name}_cap_grip" pos="0 0 {cap_grip_z}" size="0.004" rgba="0 0 0 0"/>
</body>""")
        # the cap rests on the rim through low-friction explicit pairs only, so twisting it does
        # not drag the bottle round with it
        excludes += [(f"{name}_thread", f"{name}_cap"), (name, f"{name}_cap")]
        rim = [f"{name}_w{i}" for i in range(12)] + [f"{name}_base"]
        pairs = "\n".join(
            f'<pair geom1="{name}_cap_geom" geom2="{g}" friction="0.05 0.05 0.001 0.0001 0.0001"/>'
            for g in rim
        )
    if beans:
        bx, bf = _beans(f"{name}_bean", beans, 0.0065, 0.02, radius * 0.5, (0.45, 0.25, 0.1, 1))
        xml.append(bx)
        followers.update(bf)
    return ObjectPart(
        xml="\n".join(xml),
        excludes=excludes,
        rest_z=0.0,
        sites=sites,
        followers=followers,
        unlocks=unlocks,
        equalities=eq,
        pairs=pairs,
    )


def bowl(name: str, radius: float = 0.065, height: float = 0.04) -> ObjectPart:
    """A fixed open bowl (flat bottom, polygonal wall)."""
    xml = f"""
<body name="{name}" pos="0 0 0">
  <site name="{name}" size="0.004" rgba="0 0 0 0"/>
  <geom name="{name}_bottom" type="cylinder" size="{radius} 0.003" pos="0 0 0.003" \
rgba="0.85 0.85 0.9 1"/>
  {_ring(name, radius, 0.0, height, 0.005, 16, (0.8, 0.8, 0.9, 1), 0.2)}
</body>"""
    return ObjectPart(xml=xml, free=False)


def bin(name: str, half: float = 0.06, height: float = 0.05, rocks: int = 8) -> ObjectPart:
    """A fixed open box with loose rocks (small boxes) on its floor."""
    t = 0.004
    walls = "\n  ".join(
        f'<geom name="{name}_w{i}" type="box" size="{sx} {sy} {height / 2}" '
        f'pos="{px} {py} {height / 2}" '
        f'rgba="0.35 0.4 0.45 1"/>'
        for i, (sx, sy, px, py) in enumerate(
            [(half, t, 0, half), (half, t, 0, -half), (t, half, half, 0), (t, half, -half, 0)]
        )
    )
    rock_xml, followers = [], {}
    for i in range(rocks):
        pos = (-0.02 + 0.02 * (i % 3), -0.02 + 0.02 * ((i // 3) % 3), 0.015 + 0.02 * (i // 9))
        rn = f"{name}_rock{i}"
        followers[rn] = pos
        rock_xml.append(
            f'<body name="{rn}" pos="{_f(pos)}"><freejoint name="{rn}_free"/>'
            f'<geom name="{rn}_geom" type="box" size="0.008 0.008 0.008" mass="0.01" '
            f'rgba="0.6 0.35 0.25 1" friction="1 0.02 0.001"/></body>'
        )
    xml = f"""
<body name="{name}" pos="0 0 0">
  <site name="{name}" size="0.004" rgba="0 0 0 0"/>
  <geom name="{name}_floor" type="box" size="{half} {half} {t}" pos="0 0 {t}" \
rgba="0.3 0.35 0.4 1"/>
  {walls}
</body>
""" + "\n".join(rock_xml)
    return ObjectPart(xml=xml, free=False, followers=followers)


def panel(
    name: str, half_x: float = 0.08, half_y: float = 0.06, height: float = 0.02, debris: int = 3
) -> ObjectPart:
    """A raised flat panel with loose debris in a row along y on it.

    The panel is the grey of the scoop bin's floor and the debris are the bin's rocks (size and
    colour): the scoop-trained policy, trained from scratch on that one bin, ended its "move
    gripper above the rocks" 2-4 cm off a blue panel with smaller debris and within 1 cm of this
    one (scripts/probe_primitives.py, 6 seeds each). The row is short enough (3 rocks, 2 cm
    apart) to fit between the open fingers, so a lateral push carries all of it.
    """
    deb_xml, followers = [], {}
    for i in range(debris):
        pos = (0.003 * (-1) ** i, 0.02 * (i - (debris - 1) / 2), height + 0.009)
        dn = f"{name}_debris{i}"
        followers[dn] = pos
        deb_xml.append(
            f'<body name="{dn}" pos="{_f(pos)}"><freejoint name="{dn}_free"/>'
            f'<geom name="{dn}_geom" type="box" size="0.008 0.008 0.008" mass="0.005" '
            f'rgba="0.6 0.35 0.25 1" friction="0.6 0.01 0.001"/></body>'
        )
    xml = f"""
<body name="{name}" pos="0 0 0">
  <site name="{name}" pos="0 0 {height}" size="0.004" rgba="0 0 0 0"/>
  <geom name="{name}_top" type="box" size="{half_x} {half_y} {height / 2}" pos="0 0 {height / 2}"
        rgba="0.3 0.35 0.4 1" friction="0.6 0.01 0.001"/>
</body>
""" + "\n".join(deb_xml)
    # rocks slide on the glass panel (friction 0.2) but not on each other (0.6): pushed as a row,
    # they then need less force and buckle less
    pairs = "\n".join(
        f'<pair geom1="{name}_top" geom2="{name}_debris{i}_geom" '
        'friction="0.2 0.2 0.01 0.001 0.001"/>'
        for i in range(debris)
    )
    return ObjectPart(xml=xml, free=False, followers=followers, pairs=pairs)


BUILDERS: dict[str, Callable[..., ObjectPart]] = {
    "block": block,
    "target": target,
    "drawer": drawer,
    "bottle": bottle,
    "bowl": bowl,
    "bin": bin,
    "panel": panel,
}
