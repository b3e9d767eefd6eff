"""Fakes at the hardware boundary: `FakeXArmAPI` (XArmAPI's methods, units and codes), a fake
clock, and fake OpenCV captures. Nothing here imports the SDK."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

GRIPPER_PULSE_PER_S = 1500.0
ROT_DEG_PER_S = 180.0


class FakeClock:
    """`time()` / `sleep(dt)`; `on_sleep(n)` runs before the n-th sleep returns (1-based)."""

    def __init__(self) -> None:
        self.t = 1000.0
        self.sleeps = 0
        self.on_sleep: Callable[[int], None] | None = None
        self.on_advance: list[Callable[[float], None]] = []

    def time(self) -> float:
        return self.t

    def advance(self, dt: float) -> None:
        for f in self.on_advance:
            f(dt)
        self.t += dt

    def sleep(self, dt: float) -> None:
        self.sleeps += 1
        self.advance(dt)
        if self.on_sleep:
            self.on_sleep(self.sleeps)


class FakeXArmAPI:
    """Behaves like `xarm.wrapper.XArmAPI` at its boundary.

    mm / degrees, int return codes (tuples for getters), `set_mode` taking effect on
    `set_state(0)`, state 4 = stopped, controller `error_code` making motion calls return 1.
    The pose moves toward the last `set_position` target at that call's `speed` (mm/s) as the
    clock advances; the gripper pulse (0 closed .. 850 open) moves toward its target.
    `fail` maps a method name to (n, code, controller_error): the n-th call returns `code`.
    `ceiling_mm` (None: none) is an obstacle the tool cannot rise above: motion stops there.
    """

    def __init__(
        self, clock: FakeClock, pose=(400.0, 0.0, 250.0, 180.0, 0.0, 0.0), *, connected: bool = True
    ) -> None:
        self.clock = clock
        self.pose = np.array(pose, dtype=np.float64)
        self.target = self.pose.copy()
        self.speed = 0.0
        self.gripper, self.gripper_target = 850.0, 850.0
        self.connected = connected
        self.mode, self._pending_mode = 0, 0
        self.state = 4
        self.error_code, self.warn_code = 0, 0
        self.enabled = False
        self.gripper_enabled = False
        self.calls: list[tuple[str, tuple, dict]] = []
        self.fail: dict[str, tuple[int, int, int]] = {}
        self.ceiling_mm: float | None = None
        self.created_with: tuple[str, dict] | None = None
        clock.on_advance.append(self._advance)

    def factory(self, port: str, **kwargs) -> FakeXArmAPI:
        """Use as `api_factory`: records how XArmAPI would have been constructed."""
        self.created_with = (port, kwargs)
        return self

    def names(self) -> list[str]:
        return [c[0] for c in self.calls]

    # -- simulation --

    def _advance(self, dt: float) -> None:
        if self.state in (0, 1, 2) and self.mode in (0, 7) and self.enabled:
            d = self.target[:3] - self.pose[:3]
            dist = float(np.linalg.norm(d))
            step = self.speed * dt
            self.pose[:3] = self.target[:3] if dist <= step else self.pose[:3] + d * step / dist
            if self.ceiling_mm is not None:
                self.pose[2] = min(self.pose[2], self.ceiling_mm)
            dr = (self.target[3:] - self.pose[3:] + 180.0) % 360.0 - 180.0
            self.pose[3:] += np.clip(dr, -ROT_DEG_PER_S * dt, ROT_DEG_PER_S * dt)
        if self.gripper_enabled:
            g = self.gripper_target - self.gripper
            self.gripper += float(np.clip(g, -GRIPPER_PULSE_PER_S * dt, GRIPPER_PULSE_PER_S * dt))

    def hand_guide(self, delta_mm_deg) -> None:
        """An operator pushing the arm in teach mode."""
        assert self.mode == 2, "the arm only yields to a hand in teach mode"
        self.pose += np.asarray(delta_mm_deg, dtype=np.float64)

    def _enter(self, name: str, args: tuple, kwargs: dict) -> int:
        self.calls.append((name, args, kwargs))
        if not self.connected:
            return -1
        n = sum(1 for c in self.calls if c[0] == name)
        if name in self.fail and self.fail[name][0] == n:
            _, code, err = self.fail[name]
            self.error_code = err or self.error_code
            if err:
                self.state = 4
            return code
        return 0

    def _motion_code(self) -> int:
        if self.error_code:
            return 1
        if not self.enabled or self.state not in (0, 1, 2):
            return 9
        return 0

    # -- XArmAPI surface --

    def clean_error(self) -> int:
        code = self._enter("clean_error", (), {})
        if code == 0:
            self.error_code = 0
        return code

    def clean_warn(self) -> int:
        return self._enter("clean_warn", (), {})

    def motion_enable(self, enable=True, servo_id=None) -> int:
        code = self._enter("motion_enable", (), {"enable": enable})
        if code == 0:
            self.enabled = bool(enable)
        return code

    def set_tcp_maxacc(self, acc) -> int:
        return self._enter("set_tcp_maxacc", (acc,), {})

    def set_mode(self, mode=0, detection_param=0) -> int:
        code = self._enter("set_mode", (mode,), {})
        if code == 0:
            self._pending_mode = mode
        return code

    def set_state(self, state=0) -> int:
        code = self._enter("set_state", (state,), {})
        if code:
            return code
        if state == 0:
            if self.error_code:
                return 1
            self.mode, self.state = self._pending_mode, 2
        elif state == 4:
            self.state = 4
            self.target = self.pose.copy()
        return 0

    def emergency_stop(self) -> None:
        self.calls.append(("emergency_stop", (), {}))
        self.state = 4
        self.target = self.pose.copy()

    def disconnect(self) -> None:
        self.calls.append(("disconnect", (), {}))
        self.connected = False

    def get_position(self, is_radian=None):
        code = self._enter("get_position", (), {"is_radian": is_radian})
        assert is_radian is False, "the backend must ask for degrees explicitly"
        return (code, self.pose.tolist()) if code == 0 else (code, None)

    def set_position(
        self,
        x=None,
        y=None,
        z=None,
        roll=None,
        pitch=None,
        yaw=None,
        radius=None,
        speed=None,
        mvacc=None,
        mvtime=None,
        relative=False,
        is_radian=None,
        wait=False,
        timeout=None,
        **kwargs,
    ) -> int:
        kw = dict(
            x=x,
            y=y,
            z=z,
            roll=roll,
            pitch=pitch,
            yaw=yaw,
            speed=speed,
            mvacc=mvacc,
            relative=relative,
            is_radian=is_radian,
            wait=wait,
        )
        code = self._enter("set_position", (), kw)
        if code:
            return code
        assert is_radian is False and not relative
        code = self._motion_code()
        if code:
            return code
        if self.mode not in (0, 7):
            return 51
        self.target = np.array([x, y, z, roll, pitch, yaw], dtype=np.float64)
        self.speed = float(speed)
        self.state = 1
        if wait:
            dist = float(np.linalg.norm(self.target[:3] - self.pose[:3]))
            self.clock.advance(dist / self.speed + 0.5)
        return 0

    def set_gripper_mode(self, mode) -> int:
        return self._enter("set_gripper_mode", (mode,), {})

    def set_gripper_enable(self, enable) -> int:
        code = self._enter("set_gripper_enable", (enable,), {})
        if code == 0:
            self.gripper_enabled = bool(enable)
        return code

    def set_gripper_speed(self, speed) -> int:
        return self._enter("set_gripper_speed", (speed,), {})

    def set_gripper_position(
        self, pos, wait=False, speed=None, auto_enable=False, timeout=None
    ) -> int:
        code = self._enter("set_gripper_position", (pos,), {"wait": wait})
        if code:
            return code
        if not self.gripper_enabled:
            return 103
        self.gripper_target = float(np.clip(pos, 0.0, 850.0))
        if wait:
            self.clock.advance(abs(self.gripper_target - self.gripper) / GRIPPER_PULSE_PER_S + 0.1)
        return 0

    def get_gripper_position(self):
        code = self._enter("get_gripper_position", (), {})
        return (code, self.gripper) if code == 0 else (code, None)


class FakeCapture:
    """`cv2.VideoCapture` stand-in: BGR frames whose blue channel encodes the frame count."""

    def __init__(self, source, *, opened: bool = True, size=(48, 64)) -> None:
        self.source, self.opened, self.size = source, opened, size
        self.count, self.released = 0, False

    def isOpened(self) -> bool:
        return self.opened

    def set(self, prop, value) -> bool:
        return True

    def read(self):
        self.count += 1
        img = np.zeros((*self.size, 3), dtype=np.uint8)
        img[..., 0] = self.count % 256
        img[..., 2] = 200
        return True, img

    def release(self) -> None:
        self.released = True


class FakeCameras:
    """`camera_factory`: opens FakeCaptures; sources in `missing` do not open."""

    def __init__(self, missing=()) -> None:
        self.missing = set(missing)
        self.opened: list[FakeCapture] = []

    def __call__(self, source) -> FakeCapture:
        cap = FakeCapture(source, opened=source not in self.missing)
        self.opened.append(cap)
        return cap
