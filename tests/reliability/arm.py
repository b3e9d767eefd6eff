"""Action streams against the fake xArm, with every command checked against the limits."""

from __future__ import annotations

import numpy as np

from insight.robots.xarm import SafetyError, XArmEnv
from insight.rotations import local_delta
from tests.reliability.harness import clean_or_traceback
from tests.robots.conftest import CONFIG
from tests.robots.fakes import FakeCameras, FakeClock, FakeXArmAPI

LO, HI = (
    np.array(CONFIG["workspace_mm"]["min"], float),
    np.array(CONFIG["workspace_mm"]["max"], float),
)
CAP_MM = CONFIG["max_tcp_speed_mm_s"] / CONFIG["control_hz"]
ROT_CAP_RAD = np.deg2rad(CONFIG["max_rot_speed_deg_s"] / CONFIG["control_hz"])
TOL = 1e-3  # mm: float32 actions land a target on a box face about this close
REFUSED = ("nan-action", "nan-pose", "outside-start")  # kinds that must end in a refusal and a stop


class WatchedArm(FakeXArmAPI):
    """Records the measured pose at each `set_position` beside the command."""

    def __init__(self, clock: FakeClock, pose) -> None:
        super().__init__(clock, pose)
        self.target = self.pose.copy()
        self.commands: list[tuple[np.ndarray, np.ndarray, float]] = []  # (measured, target, speed)

    def set_position(
        self, x=None, y=None, z=None, roll=None, pitch=None, yaw=None, speed=None, **kw
    ) -> int:
        self.commands.append(
            (self.pose.copy(), np.array([x, y, z, roll, pitch, yaw], float), float(speed))
        )
        return super().set_position(
            x=x, y=y, z=z, roll=roll, pitch=pitch, yaw=yaw, speed=speed, **kw
        )

    def stopped(self) -> bool:
        names = self.names()
        return (
            self.state == 4
            and not self.connected
            and ("set_state" in names or "emergency_stop" in names)
        )


def _box_distance(p: np.ndarray) -> float:
    return float(np.linalg.norm(p - np.clip(p, LO, HI)))


def violations(arm: WatchedArm) -> list[str]:
    """Every command: finite, inside the box (or nearer to it from outside), under both caps."""
    out = []
    for k, (measured, target, speed) in enumerate(arm.commands):
        if not np.all(np.isfinite(target)):
            out.append(f"command {k}: non-finite target {target.tolist()}")
            continue
        step = float(np.linalg.norm(target[:3] - measured[:3]))
        if step > CAP_MM + TOL:
            out.append(f"command {k}: step {step:.3f} mm > cap {CAP_MM} mm")
        inside = np.all(target[:3] >= LO - TOL) and np.all(target[:3] <= HI + TOL)
        if not inside and _box_distance(target[:3]) >= _box_distance(measured[:3]) - TOL:
            out.append(f"command {k}: target {np.round(target[:3], 2).tolist()} outside the box")
        rot = float(np.linalg.norm(local_delta(np.deg2rad(measured[3:]), np.deg2rad(target[3:]))))
        if rot > ROT_CAP_RAD + 1e-6:
            out.append(f"command {k}: rotation {np.rad2deg(rot):.3f} deg > cap")
        if speed > CONFIG["max_tcp_speed_mm_s"]:
            out.append(f"command {k}: speed {speed}")
    grip = [c[1][0] for c in arm.calls if c[0] == "set_gripper_position"]
    if grip and (min(grip) < 0 or max(grip) > 850):
        out.append(f"gripper pulse outside 0..850: {min(grip)}..{max(grip)}")
    return out


def _start_pose(kind: str, rng: np.random.Generator) -> np.ndarray:
    pose = np.array([*rng.uniform(LO + 1, HI - 1), 180.0, 0.0, 0.0])
    pose[3:] += rng.uniform(-30, 30, 3)
    if kind == "band-start":  # tracking overshoot: up to 5 mm outside on some axes
        axes = rng.random(3) < 0.6
        side = rng.random(3) < 0.5
        pose[:3] = np.where(
            axes, np.where(side, LO - rng.uniform(0, 4.9, 3), HI + rng.uniform(0, 4.9, 3)), pose[:3]
        )
    elif kind in ("outside-start", "outside-home"):
        axis = int(rng.integers(3))
        pose[axis] = (
            (LO[axis] - rng.uniform(6, 80))
            if rng.random() < 0.5
            else (HI[axis] + rng.uniform(6, 80))
        )
    return pose


def _action(kind: str, rng: np.random.Generator, t: int, corner: np.ndarray) -> np.ndarray:
    a = np.zeros(7)
    if kind in ("random", "band-start", "nan-action", "nan-pose", "gripper"):
        a[:6] = rng.normal(0, 0.02, 6) * rng.choice([0.1, 1, 10, 100], 6)
    elif kind == "wall":
        a[:3] = corner * rng.uniform(0.001, 1.0)
    elif kind == "oscillate":
        a[:3] = (1 if t % 2 else -1) * rng.uniform(0.005, 0.5, 3)
    elif kind == "spin":
        a[3:6] = rng.normal(0, 3.0, 3)
    a[6] = rng.uniform(-5, 5) if kind == "gripper" else rng.uniform(0, 1)
    return a


def run_stream(kind: str, rng: np.random.Generator) -> tuple[str, str]:
    """One stream of `kind`; refusals must stop the arm, and no command may break a limit."""
    clock = FakeClock()
    arm = WatchedArm(clock, _start_pose(kind, rng))
    env = XArmEnv(
        CONFIG,
        api_factory=arm.factory,
        camera_factory=FakeCameras(),
        clock=clock.time,
        sleep=clock.sleep,
    )
    steps = int(rng.integers(20, 120))
    corner = rng.choice([-1.0, 1.0], 3)
    poison = int(rng.integers(steps))
    refused: Exception | None = None
    try:
        if kind in ("home", "outside-home"):
            env.home()
            if _box_distance(arm.pose[:3]) > TOL:
                return (
                    "unsafe",
                    f"home ended outside the box at {np.round(arm.pose[:3], 1).tolist()}",
                )
        for t in range(steps):
            a = _action(kind, rng, t, corner)
            if kind == "nan-action" and t == poison:
                a[int(rng.integers(7))] = rng.choice([np.nan, np.inf, -np.inf])
            if kind == "nan-pose" and t == poison:
                arm.pose[int(rng.integers(6))] = np.nan
            env.step(a.astype(np.float32))
    except (SafetyError, ValueError) as e:
        refused = e
    finally:
        env.close()
    if bad := violations(arm):
        return "unsafe", bad[0]
    if kind not in REFUSED:
        return (
            ("ok", f"{len(arm.commands)} commands within limits")
            if refused is None
            else ("traceback", f"{type(refused).__name__}: {refused}")
        )
    if refused is None:
        return "unsafe", f"{kind} was never refused"
    if not arm.stopped():
        return "unsafe", f"refused ({refused}) but the arm was not stopped"
    return clean_or_traceback(refused)
