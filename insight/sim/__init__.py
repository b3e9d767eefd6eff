"""MuJoCo tabletop simulation: `SimEnv`, YAML-defined tasks and scripted demonstrators."""

from insight.sim.render import choose_gl_backend

choose_gl_backend()

from insight.sim.env import SimEnv  # noqa: E402
from insight.sim.tasks.registry import list_tasks, load_task_spec, make_env, spec_for_instruction  # noqa: E402

__all__ = ["SimEnv", "list_tasks", "load_task_spec", "make_env", "spec_for_instruction"]
