from __future__ import annotations

import copy

import pytest

from insight.robots.xarm import XArmEnv
from tests.robots.fakes import FakeCameras, FakeClock, FakeXArmAPI

CONFIG = {
    "type": "xarm",
    "ip": "10.0.0.7",
    "control_hz": 20,
    "workspace_mm": {"min": [250, -250, 30], "max": [550, 250, 350]},
    "max_tcp_speed_mm_s": 100,
    "max_rot_speed_deg_s": 45,
    "home_mm_deg": [400, 0, 250, 180, 0, 0],
    "cameras": {"scene": {"source": 0}, "wrist": {"source": "rtsp://cam/wrist"}},
}


@pytest.fixture
def config():
    return copy.deepcopy(CONFIG)


@pytest.fixture
def clock():
    return FakeClock()


@pytest.fixture
def arm(clock):
    return FakeXArmAPI(clock)


@pytest.fixture
def cams():
    return FakeCameras()


@pytest.fixture
def make_env(config, arm, cams, clock):
    def make(**overrides) -> XArmEnv:
        kw = dict(api_factory=arm.factory, camera_factory=cams, clock=clock.time, sleep=clock.sleep)
        kw.update(overrides)
        return XArmEnv(config, **kw)

    return make
