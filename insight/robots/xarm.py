"""UFactory xArm backend behind `RobotEnv` (xarm-python-sdk `XArmAPI`).

The SDK speaks mm and degrees; everything else here speaks SI. `to_sdk_pose`/`from_sdk_pose` and
`to_gripper_pulse`/`from_gripper_pulse` are the only unit conversions.

Motion: mode 7 (cartesian online trajectory planning) with `set_position(wait=False)` once per
control step. Each command is clipped by `safety.clip_action` (workspace box, TCP speed and
per-step rotation caps) and sent with `speed` = the TCP speed cap, so the controller enforces
it too. Any error inside a call (SDK code, Ctrl-C, bug) stops motion, then disconnects.
"""

from __future__ import annotations

import logging
import signal
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any, Literal, cast

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from insight.errors import RobotFault
from insight.robots.base import CAMERAS, HomeBlocked, Observation, StepResult
from insight.robots.cameras import Camera, CameraConfig, CaptureFactory, open_cameras
from insight.robots.safety import SafetyLimits, clip_action
from insight.rotations import apply_local_delta, local_delta

log = logging.getLogger(__name__)

GRIPPER_OPEN_PULSE = 850.0  # xArm gripper: 850 = fully open, 0 = closed
MODE_TEACH, MODE_ONLINE_CARTESIAN = 2, 7  # SDK set_mode values
STATE_READY, STATE_STOP = 0, 4
BOX_TOLERANCE_M = 0.005  # measured pose may sit this far outside the box (tracking overshoot)
_GRIPPER_DEADBAND_PULSE = 8.0
_HOME_TOL_M = 0.005  # home (or its rise) ending further than this short of its goal was held back
_AT_GOAL = 0.0001  # servo: there (m; rotation counted at _RAD_AS_M per rad), and the least progress
_RAD_AS_M = 0.1
_STALL_TICKS = 5
_ON_THE_BOX_M = 1e-6  # float32 actions put a target on a box face this far off it
# a reading may differ from the one before by what the arm can travel in between at 1.5 times the
# caps plus this; more is a glitch or a slipped frame, not motion (not checked in teach mode)
_JUMP_TOL_M, _JUMP_TOL_RAD = 0.01, float(np.deg2rad(5.0))

#: SDK API return codes (xarm/x3/code.py APIState; meanings from the SDK's xarm_api_code.md)
API_CODES: dict[int, str] = {
    -1: "not connected",
    -2: "not ready (motion not enabled or state not set)",
    -3: "API exception (bad parameter?)",
    -4: "command does not exist",
    -6: "cartesian (TCP) limit",
    -7: "joint limit",
    -8: "out of range",
    -9: "emergency stop",
    -10: "servo does not exist",
    1: "uncleared controller error",
    2: "uncleared controller warning",
    3: "reply timeout",
    4: "TCP reply length error",
    5: "TCP reply sequence error",
    6: "TCP protocol flag error",
    7: "reply does not match the command",
    8: "send error",
    9: "state not ready to move",
    10: "result invalid or execution failed",
    11: "other error",
    12: "parameter error",
    51: "mode is not correct",
    100: "wait-for-finish timeout",
    102: "end effector has a fault",
    103: "end effector not enabled",
}


class XArmError(RobotFault):
    """An SDK call returned a non-zero code (or the arm could not be reached)."""

    def __init__(self, call: str, code: int, detail: str = "") -> None:
        self.call, self.code = call, code
        meaning = API_CODES.get(code, "unknown code")
        super().__init__(
            f"xArm {call} returned code {code} ({meaning}){'; ' + detail if detail else ''}"
        )


class SafetyError(RobotFault):
    """The arm is somewhere the safety limits do not allow commanding from."""


def controller_error_text(error_code: int) -> str:
    """English title of a controller error code, from the SDK's own table when it knows it."""
    try:
        from xarm.core.config.x_code import ControllerErrorCodeMap

        return ControllerErrorCodeMap[error_code]["en"]["title"]
    except (ImportError, KeyError):
        return "see the xArm controller error table"


# ---- unit conversion: the only place mm/deg/pulses meet SI -------------------------------------


def from_sdk_pose(pose_mm_deg: Any) -> tuple[np.ndarray, np.ndarray]:
    """[x, y, z mm, roll, pitch, yaw deg] -> (position m, rpy rad), roll in [-pi/2, 3pi/2) as the
    sim and its datasets report it: the controller's (-180, 180] flips between -pi and +pi at
    every tremor of a gripper pointing down."""
    p = np.asarray(pose_mm_deg, dtype=np.float64)[:6]
    rpy = np.deg2rad(p[3:6])
    rpy[0] = (rpy[0] + np.pi / 2) % (2 * np.pi) - np.pi / 2
    return p[:3] / 1000.0, rpy


def to_sdk_pose(position_m: np.ndarray, rpy_rad: np.ndarray) -> list[float]:
    """(position m, rpy rad) -> [x, y, z mm, roll, pitch, yaw deg], roll in (-180, 180]."""
    deg = np.rad2deg(np.asarray(rpy_rad, dtype=np.float64))
    deg[0] = 180.0 - (180.0 - deg[0]) % 360.0
    return [*(np.asarray(position_m, dtype=np.float64) * 1000.0).tolist(), *deg.tolist()]


def from_gripper_pulse(pulse: float) -> float:
    """Gripper pulse (850 open .. 0 closed) -> closure in [0, 1] (1 = closed)."""
    return float(np.clip(1.0 - float(pulse) / GRIPPER_OPEN_PULSE, 0.0, 1.0))


def to_gripper_pulse(closure: float) -> float:
    return float(np.clip(1.0 - closure, 0.0, 1.0) * GRIPPER_OPEN_PULSE)


# ---- config ------------------------------------------------------------------------------------

Vec3 = tuple[float, float, float]


class Workspace(BaseModel):
    model_config = ConfigDict(extra="forbid")
    min: Vec3
    max: Vec3

    @model_validator(mode="after")
    def _ordered(self) -> Workspace:
        if any(lo >= hi for lo, hi in zip(self.min, self.max, strict=True)):
            raise ValueError(
                f"workspace_mm.min {self.min} must be below max {self.max} on every axis"
            )
        return self


class XArmConfig(BaseModel):
    """`robot:` section for `type: xarm`. Safety limits and home have no defaults on purpose."""

    model_config = ConfigDict(extra="forbid")

    type: Literal["xarm"] = "xarm"
    ip: str
    control_hz: float = Field(20.0, gt=0, le=100)
    workspace_mm: Workspace
    max_tcp_speed_mm_s: float = Field(gt=0, le=1000)
    max_rot_speed_deg_s: float = Field(gt=0, le=180)
    tcp_acc_mm_s2: float = Field(1000.0, gt=0, le=50000)
    home_mm_deg: tuple[float, float, float, float, float, float]
    gripper_speed_rpm: float = Field(2000.0, ge=1000, le=5000)
    cameras: dict[str, CameraConfig]

    @model_validator(mode="after")
    def _check(self) -> XArmConfig:
        missing = [c for c in CAMERAS if c not in self.cameras]
        if missing:
            raise ValueError(
                f"cameras must define {', '.join(CAMERAS)} (missing: {', '.join(missing)})"
            )
        lo, hi, home = self.workspace_mm.min, self.workspace_mm.max, self.home_mm_deg[:3]
        if not all(a <= h <= b for a, h, b in zip(lo, home, hi, strict=True)):
            raise ValueError(
                f"home_mm_deg position {list(home)} is outside workspace_mm {list(lo)}..{list(hi)}"
            )
        return self

    @classmethod
    def parse(cls, raw: Mapping[str, Any]) -> XArmConfig:
        """Validate a mapping; errors become one line naming every bad or missing key."""
        try:
            return cls.model_validate(dict(raw))
        except ValidationError as e:
            problems = "; ".join(
                f"{'.'.join(map(str, err['loc'])) or 'config'}: {err['msg']}" for err in e.errors()
            )
            raise ValueError(
                f"xarm robot config: {problems} (see configs/robot/xarm.yaml)"
            ) from None

    def limits(self) -> SafetyLimits:
        return SafetyLimits(
            box_min=cast(Vec3, tuple(v / 1000.0 for v in self.workspace_mm.min)),
            box_max=cast(Vec3, tuple(v / 1000.0 for v in self.workspace_mm.max)),
            max_speed_m_s=self.max_tcp_speed_mm_s / 1000.0,
            max_rot_speed_rad_s=float(np.deg2rad(self.max_rot_speed_deg_s)),
        )


# ---- the environment ---------------------------------------------------------------------------


def _default_api(ip: str, **kwargs: Any) -> Any:
    from xarm.wrapper import XArmAPI

    return XArmAPI(ip, **kwargs)


class XArmEnv:
    """`RobotEnv` on a real xArm. Use as a context manager (or call `close()`).

    `api_factory(ip, is_radian=False)` builds the SDK object (`XArmAPI` by default, a fake in
    tests); `camera_factory(source)` builds OpenCV captures. With `enable_motion=False` the arm is
    only read (for `insight robot check`): no mode/state changes, no commands.
    """

    def __init__(
        self,
        config: XArmConfig | Mapping[str, Any],
        *,
        api_factory: Callable[..., Any] = _default_api,
        # cv2.VideoCapture is overloaded for an int and a str source, not for their union
        camera_factory: CaptureFactory = cv2.VideoCapture,  # type: ignore[assignment]
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
        enable_motion: bool = True,
    ) -> None:
        self.config = config if isinstance(config, XArmConfig) else XArmConfig.parse(config)
        self.limits = self.config.limits()
        self.control_hz = self.config.control_hz
        self._clock, self._sleep = clock, sleep
        self._motion = enable_motion
        self._arm: Any = None
        self._last_gripper_pulse: float | None = None
        self._next_tick: float | None = None
        self._last_reading: tuple[float, np.ndarray, np.ndarray] | None = None
        self._teach = False
        self._saved_handlers: dict[int, Any] = {}
        self.frame_times: dict[str, float] = {}
        # cameras first: a missing camera must fail before the arm is touched
        self.cameras: dict[str, Camera] = open_cameras(
            self.config.cameras, factory=camera_factory, clock=clock
        )
        with self._failsafe():
            self._connect(api_factory)

    # -- lifecycle --

    def _connect(self, api_factory: Callable[..., Any]) -> None:
        try:
            arm = api_factory(self.config.ip, is_radian=False)
        except Exception as e:  # the SDK raises a bare Exception when the socket fails
            raise XArmError("connect", -1, f"no xArm reachable at {self.config.ip}: {e}") from None
        if not getattr(arm, "connected", False):
            raise XArmError("connect", -1, f"no xArm reachable at {self.config.ip}")
        self._arm = arm
        if not self._motion:
            return
        self._call("clean_error")
        self._call("clean_warn")
        self._call("motion_enable", enable=True)
        self._call("set_tcp_maxacc", self.config.tcp_acc_mm_s2)
        self._set_mode(MODE_ONLINE_CARTESIAN)
        self._call("set_gripper_mode", 0)
        self._call("set_gripper_enable", True)
        self._call("set_gripper_speed", self.config.gripper_speed_rpm)

    def _set_mode(self, mode: int) -> None:
        self._call("set_mode", mode)
        self._call("set_state", STATE_READY)

    @property
    def connected(self) -> bool:
        return self._arm is not None

    def close(self) -> None:
        """Stop motion, then disconnect, then release cameras. Safe to call twice."""
        arm, self._arm = self._arm, None
        try:
            if arm is not None and self._motion:
                _stop(arm)
        finally:
            try:
                if arm is not None:
                    arm.disconnect()
                    log.info("xArm: disconnected")
            finally:
                self._close_cameras()

    def _close_cameras(self) -> None:
        for cam in self.cameras.values():
            cam.close()
        self.cameras = {}

    def __enter__(self) -> XArmEnv:
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._saved_handlers[sig] = signal.signal(sig, _raise_interrupt)
        return self

    def __exit__(self, *exc: Any) -> None:
        try:
            self.close()
        finally:
            for sig, handler in self._saved_handlers.items():
                signal.signal(sig, handler)
            self._saved_handlers = {}

    @contextmanager
    def _failsafe(self) -> Iterator[None]:
        try:
            yield
        except BaseException as e:
            log.error("xArm: %s: %s; stopping and disconnecting", type(e).__name__, e)
            self.close()
            raise

    # -- SDK boundary --

    def _call(self, name: str, *args: Any, **kwargs: Any) -> Any:
        """Call an SDK method; raise `XArmError` on a non-zero code; return the value if any."""
        if self._arm is None:
            raise XArmError(name, -1, "the connection was closed")
        ret = getattr(self._arm, name)(*args, **kwargs)
        code, value = (ret[0], ret[1]) if isinstance(ret, tuple) else (ret, None)
        if code != 0:
            detail = ""
            err = int(getattr(self._arm, "error_code", 0) or 0)
            if err:
                detail = f"controller error {err}: {controller_error_text(err)}"
            raise XArmError(name, int(code), detail)
        return value

    def _require_motion(self) -> None:
        if not self._motion:
            raise RuntimeError("this XArmEnv was opened read-only (enable_motion=False)")

    def _move_to(self, position_m: np.ndarray, rpy_rad: np.ndarray, from_m: np.ndarray) -> None:
        """Send one target (already through `clip_action`), refusing one that is not finite or is
        outside the box and no nearer to it than `from_m`. No clip here: clipping a target again
        could make its step longer than the speed cap."""
        pose = np.concatenate([position_m, rpy_rad])
        if not np.all(np.isfinite(pose)):
            raise SafetyError(f"refusing a non-finite move target {pose.tolist()}")
        if self._box_distance(position_m) > _ON_THE_BOX_M and self._box_distance(
            position_m
        ) >= self._box_distance(from_m):
            raise SafetyError(
                f"refusing move target {np.round(position_m * 1000, 1).tolist()} mm outside "
                f"workspace_mm {list(self.config.workspace_mm.min)}.."
                f"{list(self.config.workspace_mm.max)}"
            )
        x, y, z, roll, pitch, yaw = to_sdk_pose(position_m, rpy_rad)
        self._call(
            "set_position",
            x=x,
            y=y,
            z=z,
            roll=roll,
            pitch=pitch,
            yaw=yaw,
            speed=self.config.max_tcp_speed_mm_s,
            mvacc=self.config.tcp_acc_mm_s2,
            is_radian=False,
            wait=False,
        )

    def _box_distance(self, p: np.ndarray) -> float:
        return float(np.linalg.norm(p - np.clip(p, self.limits.box_min, self.limits.box_max)))

    def _command_gripper(self, closure: float, *, wait: bool = False) -> None:
        pulse = to_gripper_pulse(closure)
        if (
            self._last_gripper_pulse is None
            or abs(pulse - self._last_gripper_pulse) >= _GRIPPER_DEADBAND_PULSE
        ):
            self._call("set_gripper_position", pulse, wait=wait)
            self._last_gripper_pulse = pulse

    def read_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """(position m, rpy rad) of the TCP in the base frame; a non-finite reading is a
        `SafetyError`."""
        raw = self._call("get_position", is_radian=False)
        pos, rpy = from_sdk_pose(raw)
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(rpy))):
            raise SafetyError(f"xArm get_position returned a non-finite pose {list(raw)}; stopping")
        self._check_continuity(pos, rpy)
        return pos, rpy

    def _check_continuity(self, pos: np.ndarray, rpy: np.ndarray) -> None:
        """A reading further from the previous one than the arm can move in between (at 1.5 times
        the caps, plus a margin) is a glitch or a slipped frame: commanding relative to it would
        send the arm anywhere, so it is a `SafetyError`. Not checked read-only or in teach mode."""
        now = self._clock()
        last, self._last_reading = self._last_reading, (now, pos.copy(), rpy.copy())
        if last is None or not self._motion or self._teach:
            return
        t0, p0, r0 = last
        dt = max(now - t0, 0.0)
        moved = float(np.linalg.norm(pos - p0))
        turned = float(np.linalg.norm(local_delta(r0, rpy)))
        if (
            moved > 1.5 * self.limits.max_speed_m_s * dt + _JUMP_TOL_M
            or turned > 1.5 * self.limits.max_rot_speed_rad_s * dt + _JUMP_TOL_RAD
        ):
            self._last_reading = None
            raise SafetyError(
                f"xArm measured pose jumped {moved * 1000:.0f} mm / {np.rad2deg(turned):.0f} deg "
                f"in {dt:.3f} s, more than the speed caps allow; stopping"
            )

    def controller_status(self) -> dict[str, int]:
        """Controller state, mode, error and warn codes as the SDK reports them."""
        return {
            k: int(getattr(self._arm, k, -1)) for k in ("state", "mode", "error_code", "warn_code")
        }

    def read_gripper(self) -> float:
        return from_gripper_pulse(self._call("get_gripper_position"))

    @property
    def gripper_command(self) -> float | None:
        """The closure last sent (commands inside the deadband are not sent, so not counted)."""
        return (
            None
            if self._last_gripper_pulse is None
            else from_gripper_pulse(self._last_gripper_pulse)
        )

    # -- RobotEnv --

    def observe(self) -> Observation:
        with self._failsafe():
            pos, rpy = self.read_pose()
            grip = self.read_gripper()
            t = self._clock()
            images = {}
            for name, cam in self.cameras.items():
                frame = cam.read()
                images[name], self.frame_times[name] = frame.image, frame.time_s
        state = np.array([*pos, *rpy, grip], dtype=np.float32)
        return Observation(state=state, images=images, time_s=t)

    def step(self, action: np.ndarray) -> StepResult:
        """Clip, send one EE-delta command, wait for the next control tick, observe."""
        self._require_motion()
        with self._failsafe():
            pos, rpy = self.read_pose()
            self._require_inside(pos)
            safe, reasons = clip_action(action, pos, self.limits, self.control_hz)
            self._move_to(pos + safe[:3].astype(np.float64), apply_local_delta(rpy, safe[3:6]), pos)
            self._command_gripper(float(safe[6]))
            self.wait_tick()
            obs = self.observe()
        return StepResult(
            obs,
            clipped=bool(reasons),
            info={"clip_reasons": reasons, "frame_time_s": dict(self.frame_times)},
        )

    def home(self, release: bool = True) -> Observation:
        """Open the gripper (unless `release=False`), rise straight up to the home height, then a
        straight line to `home_mm_deg`, stepping at the control rate through `clip_action` like
        any command (box, speed and rotation caps). A rise that ends short of the home height
        raises `HomeBlocked` before any sideways move; so does a final approach that stops
        short."""
        self._require_motion()
        with self._failsafe():
            if release:
                self._command_gripper(0.0, wait=True)
            pos, rpy = from_sdk_pose(self.config.home_mm_deg)
            now, now_rpy = self.read_pose()
            if now[2] < pos[2]:
                reached = self._servo_to(np.array([now[0], now[1], pos[2]]), now_rpy)
                if reached[2] < pos[2] - _HOME_TOL_M:
                    raise HomeBlocked(
                        f"xArm home: the rise stopped at z={reached[2]:.3f} m "
                        f"(home {pos[2]:.3f} m); "
                        "stopped instead of moving sideways this low"
                    )
            reached = self._servo_to(pos, rpy)
            if np.linalg.norm(reached - pos) > _HOME_TOL_M:
                raise HomeBlocked(
                    f"xArm home: stopped at {np.round(reached * 1000, 1).tolist()} mm, "
                    f"short of home {list(self.config.home_mm_deg[:3])} mm"
                )
            self._next_tick = None
        return self.observe()

    def _servo_to(self, goal_m: np.ndarray, goal_rpy: np.ndarray) -> np.ndarray:
        """Step toward a pose (its position clipped into the box), one clipped command per control
        tick, until there or no step makes progress for `_STALL_TICKS` ticks (held back); returns
        the position reached."""
        goal_m = np.clip(goal_m, self.limits.box_min, self.limits.box_max)
        best, stalled = np.inf, 0
        while stalled < _STALL_TICKS:
            pos, rpy = self.read_pose()
            delta = np.concatenate([goal_m - pos, local_delta(rpy, goal_rpy), [0.0]])
            dist = float(np.linalg.norm(delta[:3])) + float(np.linalg.norm(delta[3:6])) * _RAD_AS_M
            if dist < _AT_GOAL:
                break
            best, stalled = (dist, 0) if dist < best - _AT_GOAL else (best, stalled + 1)
            safe, _ = clip_action(delta, pos, self.limits, self.control_hz, log_level=logging.DEBUG)
            self._move_to(pos + safe[:3].astype(np.float64), apply_local_delta(rpy, safe[3:6]), pos)
            self.wait_tick()
        return self.read_pose()[0]

    def reset(self, seed: int | None = None) -> Observation:
        """Real scenes are reset by the operator (see `robots.operator`); the arm goes home."""
        return self.home()

    # -- helpers for teach-mode recording --

    def wait_tick(self) -> None:
        """Sleep until the next control tick (drops missed ticks instead of bursting)."""
        dt = 1.0 / self.control_hz
        now = self._clock()
        self._next_tick = now + dt if self._next_tick is None else self._next_tick + dt
        if self._next_tick > now:
            self._sleep(self._next_tick - now)
        else:
            self._next_tick = now

    def manual_mode(self) -> None:
        """Hand-guiding (teach) mode: the operator moves the arm, nothing is commanded."""
        self._require_motion()
        with self._failsafe():
            self._set_mode(MODE_TEACH)
            self._teach, self._last_reading = True, None

    def hold_mode(self) -> None:
        """Leave teach mode: the arm holds its pose under position control."""
        self._require_motion()
        with self._failsafe():
            self._set_mode(MODE_ONLINE_CARTESIAN)
            self._teach, self._last_reading = False, None

    def _require_inside(self, pos: np.ndarray) -> None:
        lo = np.asarray(self.limits.box_min) - BOX_TOLERANCE_M
        hi = np.asarray(self.limits.box_max) + BOX_TOLERANCE_M
        if not np.all((pos >= lo) & (pos <= hi)):  # False for NaN too
            raise SafetyError(
                f"TCP at {np.round(pos * 1000, 1).tolist()} mm is outside workspace_mm "
                f"{list(self.config.workspace_mm.min)}..{list(self.config.workspace_mm.max)}; "
                "hand-guide it inside or call home()"
            )


def _stop(arm: Any) -> None:
    """Stop state (halts motion, drops queued commands); emergency stop if that fails."""
    try:
        code = arm.set_state(STATE_STOP)
        if code != 0:
            raise XArmError("set_state", code)
        log.info("xArm: motion stopped")
    except BaseException as e:  # the stop must go out even when the normal one fails
        log.error("xArm: stop failed (%s); sending emergency_stop", e)
        arm.emergency_stop()


def _raise_interrupt(signum: int, _frame: Any) -> None:
    raise KeyboardInterrupt(f"signal {signal.Signals(signum).name}")
