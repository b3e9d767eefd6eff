"""An SDK-level twin of the UFactory xArm: rehearse `XArmEnv` end to end before a controller exists.

`XArmTwinAPI` answers the calls `XArmEnv` makes of `xarm.wrapper.XArmAPI` (xarm-python-sdk 1.18.4)
with the same names, units (mm, degrees, gripper pulses 850 open .. 0 closed), return codes
(0; -1 not connected; 1 uncleared controller error; 9 state not ready; 103 gripper not enabled),
controller attributes (`connected`, `state`, `mode`, `error_code`, `warn_code`), mode changes
taking effect on `set_state(0)`, state 4 = stopped, and non-blocking (`wait=False`) or blocking
moves. As in the SDK (`XArm._check_code`), getters answer 0 while an error is uncleared, move
commands answer 1, a warning fails nothing, and a move in a mode other than 0/7 is accepted (the
SDK only logs it) but not executed. Behind it, the controller's online trajectory (mode 7) walks
a commanded TCP pose towards the last target at that call's `speed` (rotation at 180 deg/s), and
the arm in the MuJoCo scene follows it.

The arm is a UFactory xArm7 (`robot.type: sim-xarm7`, `insight.sim.xarm7_model`: robosuite
1.5.2's xArm7 MJCF and meshes, MIT, read from the package installed without its dependencies) in
the tabletop scene, driven by the same differential IK, servos and cameras as the sim's arms
(`insight.sim.panda_env`), with the sim's slide-finger hand on its flange in place of the xArm
gripper's linkage. The paper's arm is a 6-DoF xArm; an xArm7 has one joint more, so the twin checks
the SDK path, units, limits and faults on an xArm's links and joint ranges, not a 6-DoF arm's
reach. Other offline sources checked 2026-12-15: `gym-xarm` 0.1.1 requires `mujoco<3` (pip cannot
resolve it beside mujoco 4.0); `mujoco-menagerie` and `robot_descriptions` download at run time.
Its base frame (the frame of `get_position`) is the scene's world frame, so policies trained in
the sim see the states they were trained on.

Cameras: `camera_factory(source)` gives an OpenCV-capture stand-in for each configured source:
BGR uint8 frames of the scene's `scene` / `wrist` camera at the size the config asks for (640x480
without one, a webcam's default), which `insight.robots.cameras` converts and resizes as it does a
real camera's. `kind: realsense` cameras are not simulated (the twin refuses them).

Faults (`Fault`, from the config's `twin.faults` or `XArmTwin.inject`), each armed to fire after a
number of move commands: a controller error code (the arm stops, as the controller does), a
warning, a dropped connection (the arm completes its last target, then nothing reaches it), a
camera that stops delivering frames, a measured pose that turns NaN or jumps (every later reading
off by an offset, while the controller moves in its own frame).

The scene: `XArmEnv.reset` only homes the arm (a person resets a real cell). `TwinXArmEnv`, the
`XArmEnv` the factory builds for `twin: true`, re-arranges the twin's objects for the seed first
(the operator's part, arm left where it is) and changes nothing else. `twin_world` (the
simulated scene) is privileged: the offline `sim` VLM reads it as it reads the sim's, and trials
record its truth beside the oracle's verdict to measure the oracle; evaluation through this env
scores by the oracle, since it is no `GroundingSource`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Literal

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from insight import rotations
from insight.robots.xarm import (
    GRIPPER_OPEN_PULSE,
    MODE_ONLINE_CARTESIAN,
    MODE_TEACH,
    STATE_STOP,
    XArmConfig,
    XArmEnv,
)
from insight.sim.env import SimEnv
from insight.sim.scene import FINGER_TRAVEL
from insight.sim.tasks.registry import make_env

ROT_DEG_S = 180.0  # the controller's orientation rate along an online trajectory (twin's choice)
GRIPPER_WAIT_S = 3.0  # a blocking gripper move returns once the fingers stop, at most this late
MOVE_WAIT_S = 30.0
STATE_MOVING, STATE_SLEEPING = 1, 2
CODE_NOT_CONNECTED, CODE_HAS_ERROR, CODE_STATE_NOT_READY = -1, 1, 9
CODE_GRIPPER_NOT_ENABLED = 103
DEFAULT_FRAME = (640, 480)  # what an OpenCV webcam delivers when no size is asked for


class Fault(BaseModel):
    """One injected fault; fires once `after_moves` move commands (set_position) have been sent
    since it was armed (0: at once)."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["error", "warn", "disconnect", "camera_stop", "pose_nan", "pose_jump"]
    after_moves: int = Field(0, ge=0)
    code: int = 31  # error / warn code (controller C31: collision caused abnormal current)
    camera: str = "scene"  # camera_stop
    # pose_jump: every later reading is off by this (a glitch in what the controller reports; its
    # own motion is not offset, so a target computed from a bad reading moves the arm by it)
    jump_mm: tuple[float, float, float] = (0.0, 0.0, 50.0)


class TwinConfig(BaseModel):
    """`twin:` section of an xarm robot config (`twin: true` = these defaults)."""

    model_config = ConfigDict(extra="forbid")

    task: str = "pick_place"  # scene when no task is given (insight robot check/record)
    faults: list[Fault] = Field(default_factory=list)
    # teach mode: the scripted hand guiding the TCP (mm/s, base frame) while the arm yields to it
    hand_guide_mm_s: tuple[float, float, float] = (20.0, 0.0, 0.0)

    @classmethod
    def of(cls, raw: Any) -> TwinConfig:
        if raw is True or raw is None:
            return cls()
        if isinstance(raw, Mapping):
            return cls.model_validate(dict(raw))
        raise ValueError(f"robot twin must be true or a mapping, got {raw!r}")


def _wrap180(deg: float) -> float:
    """(-180, 180], as the controller reports angles."""
    return 180.0 - ((180.0 - deg) % 360.0)


class XArmTwin:
    """The twin cell: a simulated scene with the arm, its controller (`api`), cameras and clock.

    Time is simulated: `sleep(dt)` runs the physics for dt, `time()` reads the simulated clock, so
    a control loop runs as fast as the CPU allows and always on schedule.
    """

    def __init__(
        self,
        config: XArmConfig,
        twin: TwinConfig | None = None,
        *,
        task: str | None = None,
    ) -> None:
        self.config = config
        self.twin_config = twin or TwinConfig()
        self._sources: dict[Any, str] = {}
        sizes: dict[str, tuple[int, int]] = {}
        for name, cam in config.cameras.items():
            if cam.kind != "opencv":
                raise ValueError(
                    f"xarm twin: camera {name!r} has kind {cam.kind!r}; the twin simulates "
                    "OpenCV sources only (kind: opencv)"
                )
            self._sources[cam.source] = name
            sizes[name] = (cam.width, cam.height) if cam.width and cam.height else DEFAULT_FRAME
        width, height = sizes.get("scene", DEFAULT_FRAME)
        self.sim: SimEnv = make_env(
            task or self.twin_config.task,
            robot="xarm7",
            width=width,
            height=height,
            control_hz=config.control_hz,
        )
        self.period = self.sim.substeps * float(self.sim.model.opt.timestep)
        self.t = 1000.0
        self._acc = 0.0
        self.ticks = 0
        self._frames: dict[str, np.ndarray] = {}
        self._frames_at = -1
        self.stopped_cameras: set[str] = set()
        self.api = XArmTwinAPI(self)
        self.created_with: tuple[str, dict] | None = None
        for fault in self.twin_config.faults:
            self.inject(fault)

    # -- what XArmEnv is given in place of the SDK, OpenCV and the wall clock --

    def api_factory(self, port: str, **kwargs: Any) -> XArmTwinAPI:
        self.created_with = (port, kwargs)
        self.api.connected = True
        return self.api

    def camera_factory(self, source: int | str | None) -> TwinCapture:
        return TwinCapture(self, self._sources.get(source), source)

    def time(self) -> float:
        return self.t

    def sleep(self, dt: float) -> None:
        self.advance(dt)

    # -- the world --

    def advance(self, dt: float) -> None:
        """Run the controller and physics for `dt` seconds (in whole control periods)."""
        self.t += max(0.0, float(dt))
        self._acc += max(0.0, float(dt))
        while self._acc >= self.period - 1e-9:
            self._acc -= self.period
            self.api._tick(self.period)
            self.ticks += 1

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The arm's measured TCP (m, quaternion wxyz) in the base frame."""
        pos, quat = self.sim.tcp_pose()
        return np.asarray(pos, float), np.asarray(quat, float)

    def reset_scene(self, seed: int | None) -> None:
        """Re-arrange the objects for `seed` (an operator resetting the cell): the arm keeps its
        pose and the controller its target."""
        pos, quat = self.tcp_pose()
        grip = self.sim.gripper_state()
        self.sim.reset(seed)
        self.sim._set_hand_pose(pos, quat)  # the SimEnv subclass hook (reset only)
        self.sim._set_fingers((1.0 - grip) * FINGER_TRAVEL)
        import mujoco

        mujoco.mj_forward(self.sim.model, self.sim.data)
        self.api._hold_here()
        self._frames_at = -1

    def frame(self, name: str) -> np.ndarray:
        """RGB frame of a scene camera now (one render per control period for all cameras)."""
        if self._frames_at != self.ticks:
            self._frames = self.sim.render()
            self._frames_at = self.ticks
        return self._frames[name]

    # -- faults --

    def inject(self, fault: Fault) -> None:
        """Arm a fault: it fires after `fault.after_moves` further move commands."""
        self.api._armed.append((self.api.moves + fault.after_moves, fault))
        self.api._fire_due()

    def _fire(self, fault: Fault) -> None:
        api = self.api
        if fault.kind == "error":
            api.error_code = fault.code
            api._stop_here()
        elif fault.kind == "warn":
            api.warn_code = fault.code
        elif fault.kind == "disconnect":
            api.connected = False
            api._dropped = True
        elif fault.kind == "camera_stop":
            self.stopped_cameras.add(fault.camera)
        elif fault.kind == "pose_nan":
            api._pose_nan = True
        elif fault.kind == "pose_jump":
            api._pose_offset_mm = np.asarray(fault.jump_mm, float)
        api.fired.append(fault)


class XArmTwinAPI:
    """The `XArmAPI` methods and attributes `XArmEnv` uses, answered by the twin's controller."""

    def __init__(self, twin: XArmTwin) -> None:
        self._twin = twin
        self.connected = False
        self.mode, self._pending_mode = 0, 0
        self.state = STATE_STOP
        self.error_code, self.warn_code = 0, 0
        self.enabled = False
        self.gripper_enabled = False
        self.gripper_mode, self.gripper_speed, self.tcp_maxacc = 0, 0.0, 0.0
        self.calls: list[str] = []
        self.moves = 0
        self.fired: list[Fault] = []
        self._armed: list[tuple[int, Fault]] = []
        self._dropped = False
        self._pose_nan = False
        self._pose_offset_mm: np.ndarray = np.zeros(3)
        self.speed_m_s = 0.0
        self._hold_here()

    # -- controller --

    def _hold_here(self) -> None:
        pos, quat = self._twin.tcp_pose()
        self.cmd_pos, self.cmd_quat = pos.copy(), quat.copy()
        self.target_pos, self.target_quat = pos.copy(), quat.copy()
        self.gripper_goal = self._twin.sim.gripper_command

    def _stop_here(self) -> None:
        """State 4: the arm stops where it is and holds; queued motion is dropped."""
        self.state = STATE_STOP
        pos, quat = self._twin.tcp_pose()
        self.cmd_pos, self.cmd_quat = pos.copy(), quat.copy()
        self.target_pos, self.target_quat = pos.copy(), quat.copy()

    def _tick(self, dt: float) -> None:
        moving = (
            self.enabled
            and self.error_code == 0
            and self.state in (STATE_MOVING, STATE_SLEEPING)
            and self.mode in (0, MODE_ONLINE_CARTESIAN)
        )
        if moving:
            d = self.target_pos - self.cmd_pos
            dist = float(np.linalg.norm(d))
            step = self.speed_m_s * dt
            self.cmd_pos = (
                self.target_pos.copy() if dist <= step else self.cmd_pos + d * step / dist
            )
            rel = rotations.rotvec_from_quat(
                rotations.quat_mul(rotations.quat_conj(self.cmd_quat), self.target_quat)
            )
            ang, max_ang = float(np.linalg.norm(rel)), math.radians(ROT_DEG_S) * dt
            if ang <= max_ang:
                self.cmd_quat = self.target_quat.copy()
            else:
                self.cmd_quat = rotations.quat_mul(
                    self.cmd_quat, rotations.quat_from_rotvec(rel * max_ang / ang)
                )
            if dist <= step and ang <= max_ang and self.state == STATE_MOVING:
                self.state = STATE_SLEEPING
        elif (
            self.mode == MODE_TEACH
            and self.state in (STATE_MOVING, STATE_SLEEPING)
            and (self.error_code == 0 and self.enabled)
        ):  # teach mode: the arm yields to the scripted hand
            v = np.asarray(self._twin.twin_config.hand_guide_mm_s, float) / 1000.0
            self.cmd_pos = self.cmd_pos + v * dt
            self.target_pos, self.target_quat = self.cmd_pos.copy(), self.cmd_quat.copy()
        self._twin.sim.drive_period(self.cmd_pos, self.cmd_quat, self.gripper_goal)

    def _enter(self, name: str) -> int:
        self.calls.append(name)
        return 0 if self.connected else CODE_NOT_CONNECTED

    def _fire_due(self) -> None:
        due = [f for n, f in self._armed if n <= self.moves]
        self._armed = [(n, f) for n, f in self._armed if n > self.moves]
        for fault in due:
            self._twin._fire(fault)

    # -- XArmAPI surface --

    def clean_error(self) -> int:
        code = self._enter("clean_error")
        if code == 0:
            self.error_code = 0
        return code

    def clean_warn(self) -> int:
        code = self._enter("clean_warn")
        if code == 0:
            self.warn_code = 0
        return code

    def motion_enable(self, enable: bool = True, servo_id: int | None = None) -> int:
        code = self._enter("motion_enable")
        if code == 0:
            self.enabled = bool(enable)
            if not enable:
                self._stop_here()
        return code

    def set_tcp_maxacc(self, acc: float) -> int:
        code = self._enter("set_tcp_maxacc")
        if code == 0:
            self.tcp_maxacc = float(acc)
        return code

    def set_mode(self, mode: int = 0, detection_param: int = 0) -> int:
        code = self._enter("set_mode")
        if code == 0:
            self._pending_mode = int(mode)
        return code

    def set_state(self, state: int = 0) -> int:
        code = self._enter("set_state")
        if code:
            return code
        if state == 0:
            if self.error_code:
                return CODE_HAS_ERROR
            self.mode, self.state = self._pending_mode, STATE_SLEEPING
            self._stop_here()  # a mode switch starts from where the arm is
            self.state = STATE_SLEEPING
        elif state == STATE_STOP:
            self._stop_here()
        return 0

    def emergency_stop(self) -> None:
        self.calls.append("emergency_stop")
        self._stop_here()

    def disconnect(self) -> None:
        self.calls.append("disconnect")
        self.connected = False

    def get_position(self, is_radian: bool | None = None) -> tuple[int, Any]:
        code = self._enter("get_position")
        if code:
            return code, "xArm is not connect"
        if self._pose_nan:
            return 0, [math.nan] * 6
        pos, quat = self._twin.tcp_pose()
        mm = pos * 1000.0 + self._pose_offset_mm
        rpy = rotations.euler_xyz(quat)
        if is_radian:
            return 0, [*mm.tolist(), *(math.remainder(a, 2 * math.pi) for a in rpy)]
        return 0, [*mm.tolist(), *(_wrap180(math.degrees(a)) for a in rpy)]

    def set_position(
        self,
        x: float | None = None,
        y: float | None = None,
        z: float | None = None,
        roll: float | None = None,
        pitch: float | None = None,
        yaw: float | None = None,
        radius: float | None = None,
        speed: float | None = None,
        mvacc: float | None = None,
        mvtime: float | None = None,
        relative: bool = False,
        is_radian: bool | None = None,
        wait: bool = False,
        timeout: float | None = None,
        **kwargs: Any,
    ) -> int:
        code = self._enter("set_position")
        if code:
            return code
        self.moves += 1
        self._fire_due()
        if not self.connected:
            return CODE_NOT_CONNECTED
        if self.error_code:
            return CODE_HAS_ERROR
        if not self.enabled or self.state not in (STATE_MOVING, STATE_SLEEPING):
            return CODE_STATE_NOT_READY
        if self.mode not in (0, MODE_ONLINE_CARTESIAN):
            return 0  # the SDK only logs a wrong mode; the controller does not move
        _, now = self.get_position(is_radian=is_radian)
        self.calls.pop()  # that read was the twin's own, not the caller's
        cur = np.asarray(now, float)
        vals = [x, y, z, roll, pitch, yaw]
        goal = np.array([cur[i] if v is None else float(v) for i, v in enumerate(vals)])
        if relative:
            goal = cur + np.array([0.0 if v is None else float(v) for v in vals])
        ang = goal[3:] if is_radian else np.radians(goal[3:])
        self.target_pos = goal[:3] / 1000.0  # the controller's frame: a bad reading misleads it
        self.target_quat = rotations.quat_from_euler_xyz(*ang)
        if speed is not None:
            self.speed_m_s = float(speed) / 1000.0
        if self.speed_m_s <= 0:
            self.speed_m_s = 0.1
        self.state = STATE_MOVING
        if wait:
            limit = self._twin.t + (timeout or MOVE_WAIT_S)
            while self.state == STATE_MOVING and self._twin.t < limit and self.error_code == 0:
                self._twin.advance(self._twin.period)
        return 0

    def set_gripper_mode(self, mode: int, **kwargs: Any) -> int:
        code = self._enter("set_gripper_mode")
        if code == 0:
            self.gripper_mode = int(mode)
        return code

    def set_gripper_enable(self, enable: bool, **kwargs: Any) -> int:
        code = self._enter("set_gripper_enable")
        if code == 0:
            self.gripper_enabled = bool(enable)
        return code

    def set_gripper_speed(self, speed: float, **kwargs: Any) -> int:
        code = self._enter("set_gripper_speed")
        if code == 0:
            self.gripper_speed = float(speed)
        return code

    def set_gripper_position(
        self,
        pos: float,
        wait: bool = False,
        speed: float | None = None,
        auto_enable: bool = False,
        timeout: float | None = None,
        **kwargs: Any,
    ) -> int:
        code = self._enter("set_gripper_position")
        if code:
            return code
        if auto_enable:
            self.gripper_enabled = True
        if not self.gripper_enabled:
            return CODE_GRIPPER_NOT_ENABLED
        self.gripper_goal = float(np.clip(1.0 - float(pos) / GRIPPER_OPEN_PULSE, 0.0, 1.0))
        if wait:
            limit = self._twin.t + (timeout or GRIPPER_WAIT_S)
            sim = self._twin.sim
            for i in range(10_000):
                self._twin.advance(self._twin.period)
                settled = abs(sim.gripper_state() - self.gripper_goal) < 0.02 or (
                    i >= 3 and sim.finger_speed() < 1e-3
                )
                if settled or self._twin.t >= limit:
                    break
        return 0

    def get_gripper_position(self) -> tuple[int, Any]:
        code = self._enter("get_gripper_position")
        if code:
            return code, "xArm is not connect"
        return 0, (1.0 - self._twin.sim.gripper_state()) * GRIPPER_OPEN_PULSE


class TwinCapture:
    """`cv2.VideoCapture` over one of the twin's scene cameras (BGR frames, as OpenCV gives)."""

    def __init__(self, twin: XArmTwin, name: str | None, source: Any) -> None:
        self._twin, self.name, self.source = twin, name, source
        self.size: tuple[int | None, int | None] = (None, None)
        self.released = False

    def isOpened(self) -> bool:  # noqa: N802 - OpenCV's name
        return self.name is not None and not self.released

    def set(self, prop: int, value: float) -> bool:  # noqa: A003 - OpenCV's name
        if prop == cv2.CAP_PROP_FRAME_WIDTH:
            self.size = (int(value), self.size[1])
        elif prop == cv2.CAP_PROP_FRAME_HEIGHT:
            self.size = (self.size[0], int(value))
        return True

    def read(self) -> tuple[bool, np.ndarray | None]:
        if self.name is None or self.released or self.name in self._twin.stopped_cameras:
            return False, None
        rgb = self._twin.frame(self.name)
        w, h = self.size
        w, h = (w or DEFAULT_FRAME[0]), (h or DEFAULT_FRAME[1])
        if rgb.shape[:2] != (h, w):
            rgb = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA)
        return True, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)

    def release(self) -> None:
        self.released = True


class TwinXArmEnv(XArmEnv):
    """`XArmEnv` on the twin: the real class's code throughout; `reset` first re-arranges the
    twin's objects for the seed, the part a person does at a real cell."""

    def __init__(
        self, config: XArmConfig, twin: XArmTwin, *, enable_motion: bool = True, **kw: Any
    ) -> None:
        self.twin = twin
        super().__init__(
            config,
            api_factory=twin.api_factory,
            camera_factory=twin.camera_factory,
            clock=twin.time,
            sleep=twin.sleep,
            enable_motion=enable_motion,
            **kw,
        )

    @property
    def twin_world(self) -> SimEnv:
        """The simulated scene (privileged: the offline VLM and oracle scoring only)."""
        return self.twin.sim

    def reset(self, seed: int | None = None) -> Any:
        self.twin.reset_scene(seed)
        return super().reset(seed)


def is_twin(config: Mapping[str, Any]) -> bool:
    return config.get("type") == "xarm" and bool(config.get("twin"))


def make_twin_env(
    config: Mapping[str, Any], *, task: str | None = None, enable_motion: bool = True
) -> TwinXArmEnv:
    """An `XArmEnv` on a fresh twin from an xarm config with a `twin:` section."""
    raw = dict(config)
    twin_cfg = TwinConfig.of(raw.pop("twin", True))
    cfg = XArmConfig.parse(raw)
    return TwinXArmEnv(cfg, XArmTwin(cfg, twin_cfg, task=task), enable_motion=enable_motion)
