"""Headless OpenGL selection. Must run before `mujoco` is first imported (it binds GL then)."""

from __future__ import annotations

import ctypes.util
import os


def choose_gl_backend() -> str:
    """Keep an explicit MUJOCO_GL; otherwise EGL when libEGL exists, else OSMesa."""
    if os.environ.get("MUJOCO_GL"):
        return os.environ["MUJOCO_GL"]
    backend = "egl" if ctypes.util.find_library("EGL") else "osmesa"
    if backend == "osmesa":
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
    os.environ["MUJOCO_GL"] = backend
    return backend
