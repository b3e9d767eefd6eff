"""`SimEnv`: the MuJoCo tabletop behind the `RobotEnv` and `GroundingSource` interfaces.

Control: each 20 Hz action moves a commanded target pose; over the 25 physics substeps the
mocap body is walked towards it, never more than a few cm / a fraction of a radian from the
hand, so a blocked hand pushes with bounded force instead of winding up. Rotations are
applied in the gripper frame. The finger actuator target is rate limited so fingers cannot
tunnel through thin parts.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import mujoco
import numpy as np

from insight import rotations
from insight.robots.base import CAMERAS, HomeBlocked, Observation, StepResult
from insight.robots.safety import SafetyLimits, clip_action
from insight.schemas import GapMotion, TaskSpec
from insight.sim.objects import BUILDERS, ObjectPart
from insight.sim.scene import FINGER_TRAVEL, HOME_POS, HOME_QUAT, TIMESTEP, build_mjcf
from insight.sim.tasks.config import TaskConfig

DEFAULT_LIMITS = SafetyLimits(
    box_min=(-0.3, -0.35, 0.004),
    box_max=(0.3, 0.3, 0.4),
    max_speed_m_s=0.3,
    max_rot_speed_rad_s=2.5,
)
MOCAP_LEASH_M = 0.02
MOCAP_LEASH_RAD = 0.3
FINGER_SPEED = 0.15  # m/s per finger
MOCAP_CHUNK = 5  # substeps between mocap/finger target updates (10 ms)
RISE_WINDOW = 10  # control steps over which a free rise climbs ~10 cm (at the speed cap)
RISE_MIN_M = 0.005  # a rise that climbs less than this over the window is held back


class SimEnv:
    """One task's scene. `privileged()` and the GroundingSource methods are for scoring only.

    The robot is the floating mocap gripper; a subclass swaps it (`insight.sim.panda_env.PandaEnv`)
    by overriding `_make_model`, `_bind_robot`, `tcp_pose`, `_set_hand_pose`, `_command_pose` and
    `_drive` (where the interpolated, leashed pose goes each 10 ms).
    """

    ROBOT_JOINT_PREFIXES: tuple[str, ...] = ("finger",)  # robot joints: not in privileged()
    LEASH_M, LEASH_RAD = MOCAP_LEASH_M, MOCAP_LEASH_RAD  # how far the drive may lead the hand

    def __init__(
        self,
        task: TaskConfig,
        *,
        width: int = 64,
        height: int = 64,
        cameras: tuple[str, ...] = CAMERAS,
        limits: SafetyLimits | None = DEFAULT_LIMITS,
        control_hz: float = 20.0,
        finger_limit_solref: tuple[float, float] | None = None,
    ) -> None:
        """`finger_limit_solref` (time constant, damping ratio) stiffens the fingers' joint
        limits: MuJoCo's default (0.02, 1), as soft as the hand's weld to its target, lets a hand
        pressed on a cabinet spread its fingers centimetres past their range. An experiment's
        setting (robot preset `sim-stiff-fingers`, `scripts/probe_retreat.py
        --finger-limit-solref`); every base was built with the default."""
        if limits is None:
            raise ValueError(
                "safety limits are mandatory in SimEnv; widen the box instead of disabling it"
            )
        unknown = set(cameras) - set(CAMERAS)
        if unknown:
            raise ValueError(f"unknown camera(s) {sorted(unknown)}; available: {list(CAMERAS)}")
        self.task = task
        self.limits = task.workspace_limits(limits, HOME_POS)  # the task's box, inside the robot's
        self.control_hz = float(control_hz)
        self.substeps = max(1, round(1.0 / (self.control_hz * TIMESTEP)))
        self.cameras = tuple(cameras)
        self.width, self.height = int(width), int(height)
        self.parts: dict[str, ObjectPart] = {
            name: BUILDERS[o.builder](name, **o.params) for name, o in task.objects.items()
        }
        self.model = self._make_model()
        if finger_limit_solref is not None:
            for name in ("finger_l", "finger_r"):
                self.model.jnt_solref[self.model.joint(name).id] = finger_limit_solref
        self.data = mujoco.MjData(self.model)
        self._bind_robot()
        self._renderer: mujoco.Renderer | None = None
        self._target_pos = HOME_POS.copy()
        self._target_quat = HOME_QUAT.copy()
        self._finger_goal = FINGER_TRAVEL
        self.seed: int | None = None
        self.reset(0)

    # ----------------------------------------------------------------- RobotEnv
    def reset(self, seed: int | None = None) -> Observation:
        from insight.sim.tasks.placement import place_objects

        self.seed = seed
        rng = np.random.default_rng(seed)
        mujoco.mj_resetData(self.model, self.data)
        self.data.eq_active[:] = self.model.eq_active0
        self._set_hand_pose(HOME_POS, HOME_QUAT)
        self._set_fingers(FINGER_TRAVEL)
        place_objects(self, rng)
        for joint, (lo, hi) in self.task.joints.items():
            self.data.qpos[self.model.joint(joint).qposadr[0]] = rng.uniform(lo, hi)
        mujoco.mj_forward(self.model, self.data)
        for _ in range(5):  # let objects settle onto the table before the first frame
            self._physics_step()
        self._reset_z = self.data.xpos[:, 2].copy()
        return self.observe()

    def step(self, action: np.ndarray) -> StepResult:
        a, reasons = clip_action(
            np.asarray(action, dtype=np.float64),
            self._target_pos,
            self.limits,
            self.control_hz,
            log_level=logging.INFO,
        )
        a = a.astype(np.float64)
        self._target_pos = self._target_pos + a[:3]
        self._target_quat = rotations.quat_mul(
            self._target_quat, rotations.quat_from_rotvec(a[3:6])
        )
        self._finger_goal = (1.0 - float(a[6])) * FINGER_TRAVEL
        self._physics_step()
        self._apply_unlocks()
        return StepResult(
            observation=self.observe(), clipped=bool(reasons), info={"clip_reasons": reasons}
        )

    def drive_period(self, pos: np.ndarray, quat: np.ndarray, gripper: float) -> None:
        """One control period of physics towards an absolute TCP pose (clipped into the box) and
        gripper closure in [0, 1], without rendering and without `clip_action`: for a controller
        simulated on top of the scene (the xArm SDK twin, `insight.sim.xarm_twin`), which
        applies its own speed limits and whose commands come through `XArmEnv`'s clip."""
        lo, hi = self.limits.box_min, self.limits.box_max
        self._target_pos = np.clip(np.asarray(pos, dtype=np.float64), lo, hi)
        self._target_quat = np.asarray(quat, dtype=np.float64)
        self._finger_goal = (1.0 - float(np.clip(gripper, 0.0, 1.0))) * FINGER_TRAVEL
        self._physics_step()
        self._apply_unlocks()

    def observe(self) -> Observation:
        pos, quat = self.tcp_pose()
        state = np.concatenate([pos, rotations.euler_xyz(quat), [self.gripper_state()]]).astype(
            np.float32
        )
        return Observation(state=state, images=self.render(), time_s=float(self.data.time))

    def home(
        self,
        release: bool = True,
        max_steps: int = 120,
        act: Callable[[np.ndarray], object] | None = None,
    ) -> Observation:
        """Drive (not teleport) back to the home pose: release, rise straight up, then return.

        Releasing and rising first matters: a hand still closed on a drawer handle would drag the
        drawer along on its way home, and a low sideways path sweeps through what it just placed.
        A rise that stalls below the home height raises `HomeBlocked` (open fingers hooked under
        a drawer bar once dragged the closed drawer 4 cm open on the way back). `act` issues each
        command (default `step`; the scripted demonstrator passes its own, to record them).
        `release=False` keeps the gripper's command throughout (a task that ends holding what it
        took).
        """
        act = act or self.step
        grip = 0.0 if release else self.gripper_command
        for _ in range(max_steps // 4 if release else 0):  # release in place
            if self.gripper_command <= 0.0 and self.gripper_state() < 0.05:
                break
            act(np.zeros(7))
        heights: list[float] = []
        for _ in range(max_steps):  # rise to the home height
            z = float(self.tcp_pose()[0][2])
            if HOME_POS[2] - z < 0.003:
                break
            heights.append(z)
            if len(heights) > RISE_WINDOW and z - heights[-1 - RISE_WINDOW] < RISE_MIN_M:
                raise HomeBlocked(
                    f"home: the rise is held back at z={z:.3f} m (home {HOME_POS[2]:.2f} m): "
                    f"stopped instead of moving sideways this low"
                )
            act(np.array([0.0, 0.0, HOME_POS[2] - z, 0.0, 0.0, 0.0, grip]))
        for _ in range(max_steps):
            pos, quat = self.tcp_pose()
            dp = HOME_POS - pos
            dr = rotations.rotvec_from_quat(
                rotations.quat_mul(rotations.quat_conj(quat), HOME_QUAT)
            )
            if (
                np.linalg.norm(dp) < 0.003
                and np.linalg.norm(dr) < 0.02
                and (not release or self.gripper_state() < 0.05)
            ):
                break
            act(np.concatenate([dp, dr, [grip]]))
        return self.observe()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ---------------------------------------------------------- GroundingSource
    def task_spec(self) -> TaskSpec:
        return self.task.task_spec()

    def is_success(self) -> bool:
        from insight.sim.tasks.predicates import evaluate

        return evaluate(self.task.success, self)

    def is_primitive_done(self, label: str) -> bool:
        from insight.sim.tasks.predicates import evaluate

        return evaluate(self._done_spec(label), self)

    def _done_spec(self, label: str) -> dict:
        step = self.task.step(label)
        if step.done is None:
            raise ValueError(f"task {self.task.name!r}: primitive {label!r} has no done predicate")
        return step.done

    def success_margin(self) -> float:
        from insight.sim.tasks.margins import margin

        return margin(self.task.success, self)

    def primitive_margin(self, label: str) -> float:
        from insight.sim.tasks.margins import margin

        return margin(self._done_spec(label), self)

    def gap_motion(self, label: str) -> GapMotion:
        from insight.sim.tasks.gaps import gap_motion

        step = self.task.step(label)
        if step.gap is None:
            raise ValueError(
                f"task {self.task.name!r}: primitive {label!r} has no gap motion defined"
            )
        return gap_motion(step.gap, self)

    # ---------------------------------------------------------------- privileged
    def privileged(self) -> dict:
        """Object poses and joint positions: for success checks and the offline VLM only."""
        m, d = self.model, self.data
        objects = {}
        for name in self.parts:
            b = m.body(name).id
            objects[name] = {"pos": d.xpos[b].tolist(), "quat": d.xquat[b].tolist()}
        joints = {
            m.joint(j).name: float(d.qpos[m.jnt_qposadr[j]])
            for j in range(m.njnt)
            if int(m.jnt_type[j])
            in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
            and not m.joint(j).name.startswith(self.ROBOT_JOINT_PREFIXES)
        }
        pos, quat = self.tcp_pose()
        return {
            "objects": objects,
            "joints": joints,
            "tcp": {"pos": pos.tolist(), "quat": quat.tolist()},
            "gripper": self.gripper_state(),
            "time_s": float(d.time),
        }

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.data.xpos[self._hand].copy(), self.data.xquat[self._hand].copy()

    def gripper_state(self) -> float:
        """0 = fully open, 1 = fingers touching."""
        q = float(self.data.qpos[self._finger_qadr])
        return float(np.clip(1.0 - q / FINGER_TRAVEL, 0.0, 1.0))

    @property
    def gripper_command(self) -> float:
        return 1.0 - self._finger_goal / FINGER_TRAVEL

    def finger_speed(self) -> float:
        return abs(float(self.data.qvel[self.model.joint("finger_l").dofadr[0]]))

    def site_pos(self, name: str) -> np.ndarray:
        return self.data.site(name).xpos.copy()

    def body_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        b = self.data.body(name)
        return b.xpos.copy(), b.xquat.copy()

    def rest_height(self, body: str) -> float:
        """Where `body` rests: a task object's height above the table when upright; for a body
        inside one (a bottle's cap) the height it settled at when the scene was reset."""
        part = self.parts.get(body)
        return part.rest_z if part is not None else float(self._reset_z[self.model.body(body).id])

    def joint_q(self, name: str) -> float:
        return float(self.data.qpos[self.model.joint(name).qposadr[0]])

    def touching(self, body: str) -> set[str]:
        """Names of gripper bodies (finger_l, finger_r, hand) in contact with `body` or its
        children."""
        m, d = self.model, self.data
        root = m.body(body).id
        grip = {m.body(n).id: n for n in ("finger_l", "finger_r", "hand")}
        out: set[str] = set()
        for i in range(d.ncon):
            b1, b2 = m.geom_bodyid[d.contact[i].geom1], m.geom_bodyid[d.contact[i].geom2]
            for g, o in ((b1, b2), (b2, b1)):
                if g in grip and self._descends(o, root):
                    out.add(grip[g])
        return out

    def _descends(self, b: int, root: int) -> bool:
        while b > 0:
            if b == root:
                return True
            b = self.model.body_parentid[b]
        return False

    # ------------------------------------------------------------------ internals
    def _make_model(self) -> mujoco.MjModel:
        return mujoco.MjModel.from_xml_string(build_mjcf(self.parts, self.width, self.height))

    def _bind_robot(self) -> None:
        self._hand = self.model.body("hand").id
        self._mocap = self.model.body("mocap").mocapid[0]
        self._finger_qadr = self.model.joint("finger_l").qposadr[0]

    def _command_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The pose the robot is being driven to now (where each step's interpolation starts)."""
        return self.data.mocap_pos[self._mocap].copy(), self.data.mocap_quat[self._mocap].copy()

    def _drive(self, pos: np.ndarray, quat: np.ndarray) -> None:
        """Drive the hand towards this pose over the next substeps."""
        self.data.mocap_pos[self._mocap] = pos
        self.data.mocap_quat[self._mocap] = quat

    def _set_hand_pose(self, pos: np.ndarray, quat: np.ndarray) -> None:
        adr = self.model.joint("hand_free").qposadr[0]
        self.data.qpos[adr : adr + 3] = pos
        self.data.qpos[adr + 3 : adr + 7] = quat
        self.data.mocap_pos[self._mocap] = pos
        self.data.mocap_quat[self._mocap] = quat
        self._target_pos, self._target_quat = np.array(pos, float), np.array(quat, float)

    def _set_fingers(self, q: float) -> None:
        for j in ("finger_l", "finger_r"):
            self.data.qpos[self.model.joint(j).qposadr[0]] = q
        self.data.ctrl[0] = q
        self._finger_goal = q

    def _physics_step(self) -> None:
        m, d = self.model, self.data
        start_pos, start_quat = self._command_pose()
        dpos = self._target_pos - start_pos
        drot = rotations.rotvec_from_quat(
            rotations.quat_mul(rotations.quat_conj(start_quat), self._target_quat)
        )
        chunks = [MOCAP_CHUNK] * (self.substeps // MOCAP_CHUNK) + [self.substeps % MOCAP_CHUNK]
        done = 0
        for n_sub in filter(None, chunks):
            done += n_sub
            frac = done / self.substeps
            hand_pos, hand_quat = self.tcp_pose()
            want = start_pos + frac * dpos
            off = want - hand_pos
            n = float(np.linalg.norm(off))
            if n > self.LEASH_M:
                want = hand_pos + off * (self.LEASH_M / n)
            qwant = rotations.quat_mul(start_quat, rotations.quat_from_rotvec(frac * drot))
            rel = rotations.rotvec_from_quat(
                rotations.quat_mul(rotations.quat_conj(hand_quat), qwant)
            )
            ang = float(np.linalg.norm(rel))
            if ang > self.LEASH_RAD:
                qwant = rotations.quat_mul(
                    hand_quat, rotations.quat_from_rotvec(rel * (self.LEASH_RAD / ang))
                )
            self._drive(want, qwant)
            max_dq = FINGER_SPEED * TIMESTEP * n_sub
            d.ctrl[0] += float(np.clip(self._finger_goal - d.ctrl[0], -max_dq, max_dq))
            mujoco.mj_step(m, d, nstep=n_sub)
        # anti wind-up: the commanded target never runs away from a blocked hand
        hand_pos, hand_quat = self.tcp_pose()
        off = self._target_pos - hand_pos
        n = float(np.linalg.norm(off))
        if n > self.LEASH_M:
            self._target_pos = hand_pos + off * (self.LEASH_M / n)
        rel = rotations.rotvec_from_quat(
            rotations.quat_mul(rotations.quat_conj(hand_quat), self._target_quat)
        )
        ang = float(np.linalg.norm(rel))
        if ang > self.LEASH_RAD:
            self._target_quat = rotations.quat_mul(
                hand_quat, rotations.quat_from_rotvec(rel * (self.LEASH_RAD / ang))
            )

    def _apply_unlocks(self) -> None:
        """Screw threads: a cap's weld lets go once its hinge has turned far enough."""
        for part in self.parts.values():
            for joint, angle, eq in part.unlocks:
                if self.joint_q(joint) >= angle:
                    self.data.eq_active[self.model.equality(eq).id] = 0

    def render(self) -> dict[str, np.ndarray]:
        if not self.cameras:
            return {}
        if self._renderer is None:
            try:
                self._renderer = mujoco.Renderer(self.model, self.height, self.width)
            except mujoco.FatalError as e:
                raise RuntimeError(
                    f"no headless OpenGL context ({e}); set MUJOCO_GL=egl (or osmesa) before "
                    "mujoco is first imported, e.g. import insight.sim first"
                ) from None
        out = {}
        for cam in self.cameras:
            self._renderer.update_scene(self.data, camera=cam)
            out[cam] = self._renderer.render().copy()
        return out

    def __enter__(self) -> SimEnv:
        return self

    def __exit__(self, *_) -> None:
        self.close()
