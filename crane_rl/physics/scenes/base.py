"""Shared PyBullet machinery for crane scenes: a cable pendulum hanging from a prescribed suspension point.

The thesis's model (section 2.1, eqs. 2.2-2.3) is a point-mass spherical pendulum on an
inextensible, massless cable whose suspension point (the boom tip or the trolley) moves as the
ship and the "strong enough" crane drives (section 3.3) prescribe. Nothing but the pendulum has
dynamics of its own: the ship motion comes from a record and the drives follow their rate-limited
commands exactly. So PyBullet simulates only the pendulum, and the crane is kinematics:

* the pendulum is one fixed-base multibody: two free revolute cable joints (the thesis's angle
  sequence, Fig. 2.1: in-plane about -y, then out-of-plane about the new x, in a base frame
  turned to the crane's heading at reset), a prismatic hoist joint and the point-like payload;
* it is simulated in the frame that translates (without rotating) with the suspension point.
  In that frame every body feels the uniform inertial force ``-m a_tip``, which is exactly a change
  of gravity: ``g_eff = g - a_tip`` (no Coriolis or centrifugal terms, the frame does not rotate);
* each control period, the scene gets the suspension point's positions at the period's end and
  one physics substep before it from the crane kinematics (subclasses) and splits the period into
  two pieces (one if physics_hz == control_hz) of constant ``g_eff`` (``_piece_matrices``). Their
  accelerations give the relative motion the same total kick and the same moment (effect on the
  position at the period's end) as the substep-by-substep second differences of the suspension
  point's positions that a position-driven chain would impose under Bullet's semi-implicit Euler
  scheme, so the two agree at every control step up to the variation of the acceleration within
  a piece. Bullet integrates each piece in its fixed substeps (``physics_hz``), in one
  ``stepSimulation`` call where its time accumulator allows (``_bullet_steps_exactly``);
* the fixed base is then moved to the new suspension point, so Bullet's link positions are
  inertial; its link velocities are relative to the suspension point.

Damping is the thesis's combined friction/air term (eqs. 2.2-2.3): a force ``-2 c m v`` on the
payload with ``v`` its *absolute* velocity. It is applied per piece at the piece's mid-point
velocity (extrapolated from the last two control steps), at the payload's centre; Bullet's own
link and joint damping are off. The hoist is a velocity motor at the commanded (clipped) rate.

Before this design every ship and crane joint was a motor-driven link in one 11-link chain; the
motors dominated Bullet's cost. ``tests/test_scene_golden.py`` pins the current scenes to
trajectories recorded with that model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from crane_rl.physics.bullet import connect, pybullet
from crane_rl.physics.crane_config import CraneConfig
from crane_rl.physics.drives import RateLimitedDrives
from crane_rl.physics.kinematics import heading_radial, payload_offset_from_angles, rot_z, sway_angles
from crane_rl.util.checks import require_divides, require_range

# The hoist is a stiff servo: its force limit is far above any cable tension, so the cable length
# follows its target exactly (the thesis's inextensible cable).
HOIST_FORCE = 1e12
_IDENTITY = (0.0, 0.0, 0.0, 1.0)
_CABLE_IN, _CABLE_OUT, _PAYLOAD = 0, 1, 2


@dataclass
class SceneState:
    """What the scene measured at the end of a control step (SI units, radians).

    ``drive_saturation``: which limit clipped each drive in the step, shape (3, n_drives), rows
    ``crane_rl.physics.drives.SATURATION_KINDS`` (rate, accel, travel); ``drive_saturated`` is
    their OR."""

    t: float
    sway_in: float
    sway_out: float
    sway_in_rate: float
    sway_out_rate: float
    drive_position: np.ndarray
    drive_rate: np.ndarray
    drive_saturated: np.ndarray
    drive_saturation: np.ndarray
    cable_length: float
    suspension_point: np.ndarray
    payload_position: np.ndarray
    payload_velocity: np.ndarray
    platform_pose: np.ndarray = field(default_factory=lambda: np.zeros(6))
    platform_rate: np.ndarray = field(default_factory=lambda: np.zeros(6))
    platform_accel: np.ndarray = field(default_factory=lambda: np.zeros(6))
    diverged: bool = False


class CraneScene:
    """Base class: the pendulum multibody and its stepping; subclasses supply the crane.

    Subclasses implement ``_suspension_at_step_end`` (advance their drives and ship record by one
    control period; return the suspension point's inertial position one physics substep before the
    period's end and at its end, and its velocity at the end), ``_heading`` (the in-plane
    direction), ``_platform_state`` and the visual-only crane bodies.

    ``pieces`` lists the (substeps, duration) of the constant-gravity pieces of a control period
    (two, or one when physics_hz == control_hz); ``calls_per_step`` is the number of
    ``stepSimulation`` calls that integrate them.
    """

    def __init__(self, config: CraneConfig, gui: bool = False):
        physics_hz, control_hz = config.physics_hz, config.control_hz
        self.substeps = require_divides(physics_hz, control_hz)
        self.physics_dt = 1.0 / physics_hz
        self.control_dt = 1.0 / control_hz
        self.damping = float(config.damping)
        self.gravity = float(config.gravity)
        self.gui = gui
        self.client = connect(gui)
        self._cid = self.client._client
        self.pieces = control_pieces(self.substeps, self.physics_dt)
        # A piece is one stepSimulation call of n fixed substeps (gravity and applied forces stay in
        # force for all of them) where Bullet's time accumulator takes exactly n; otherwise n calls.
        one_call = all(_bullet_steps_exactly(n, tau) for n, tau in self.pieces)
        self._calls_per_piece = [1 if one_call else n for n, _ in self.pieces]
        self.calls_per_step = sum(self._calls_per_piece)
        self._set_piece_parameters = one_call and len({n for n, _ in self.pieces}) > 1
        self._forcing = self._piece_matrices()
        self._call_times = self._call_start_times()
        self._gravity_vector = np.array([0.0, 0.0, self.gravity])
        self._hoist_velocity = float("nan")  # the hoist motor's current target (m/s)
        self._end_fractions = np.array([(self.substeps - 1) / self.substeps, 1.0])  # a substep before the end, the end
        self._base_orientation = _IDENTITY
        self.client.setPhysicsEngineParameter(
            fixedTimeStep=self.pieces[0][1] if one_call else self.physics_dt,
            numSubSteps=self.pieces[0][0] if one_call else 0,
            numSolverIterations=int(config.solver_iterations),
            deterministicOverlappingPairs=1,
        )
        self.payload_mass = float(config.payload_mass)
        self.body = self._build_pendulum(config.payload_size, config.cable_length)
        self.drives = RateLimitedDrives(config.drive_limits(), self.control_dt)
        self.hoist_rate_max = float(config.hoist_rate_max)
        self.cable_length_min, self.cable_length_max = float(config.cable_length_min), float(config.cable_length_max)
        self.cable_length = self.cable_length_min
        self.hoist_rate = 0.0
        self.hoist_command = 0.0
        self.drive_command = np.zeros(len(self.drives.position))
        self.t = 0.0
        self._external_force = np.zeros(3)  # on the payload during the current control period (N)
        self.state: SceneState | None = None
        self._tip = np.zeros(3)
        self._tip_velocity = np.zeros(3)
        self._tip_backward_velocity = np.zeros(3)
        self._relative_velocity = np.zeros(3)
        self._previous_relative_velocity = np.zeros(3)
        self._create_visuals()

    # -- construction -------------------------------------------------------------------------
    def _build_pendulum(self, payload_size: tuple[float, float, float], reference_length: float) -> int:
        c = self.client
        box = c.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=[s / 2 for s in payload_size], rgbaColor=[0.7, 0.1, 0.1, 1]
        )
        # The cable-joint links sit at the pivot: their mass does not swing, and their inertia
        # (2.5e-7 of the pendulum's m L^2) only keeps Bullet's articulated inertias regular.
        cable_mass = 2.5e-3 * self.payload_mass
        cable_inertia = (cable_mass * 1e-4 * reference_length**2,) * 3
        body = c.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=-1,
            baseVisualShapeIndex=-1,
            basePosition=[0.0, 0.0, 0.0],
            linkMasses=[cable_mass, cable_mass, self.payload_mass],
            linkCollisionShapeIndices=[-1] * 3,
            linkVisualShapeIndices=[-1, -1, box],
            linkPositions=[[0.0, 0.0, 0.0]] * 3,
            linkOrientations=[_IDENTITY] * 3,
            linkInertialFramePositions=[[0.0, 0.0, 0.0]] * 3,
            linkInertialFrameOrientations=[_IDENTITY] * 3,
            linkParentIndices=[0, 1, 2],
            linkJointTypes=[pybullet.JOINT_REVOLUTE, pybullet.JOINT_REVOLUTE, pybullet.JOINT_PRISMATIC],
            linkJointAxis=[(0.0, -1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0)],
        )
        if body < 0:
            raise RuntimeError("PyBullet refused to create the pendulum multibody")
        c.changeDynamics(body, -1, linearDamping=0.0, angularDamping=0.0)
        for link, inertia in (
            (_CABLE_IN, cable_inertia),
            (_CABLE_OUT, cable_inertia),
            (_PAYLOAD, self._payload_inertia(self.payload_mass)),
        ):
            c.changeDynamics(
                body, link, localInertiaDiagonal=inertia, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0
            )
        c.setJointMotorControlArray(
            body, [_CABLE_IN, _CABLE_OUT], pybullet.VELOCITY_CONTROL, targetVelocities=[0.0, 0.0], forces=[0.0, 0.0]
        )
        return body

    def _visual_body(self, shape: int) -> int:
        """A massless, collision-free body that only shows a crane part (moved by ``_place_visuals``)."""
        return self.client.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=shape)

    # -- subclasses -------------------------------------------------------------------------
    def _suspension_at_step_end(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance drives (``self.drive_command``) and ship by one control period; return the
        suspension point's inertial position one physics substep before the period's end and at
        its end, and its velocity at the end."""
        raise NotImplementedError

    def _heading(self) -> float:
        """Inertial heading (rad, from x towards y) of the vertical plane that defines "in-plane"."""
        raise NotImplementedError

    def _platform_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ship (sway, surge, heave, roll, pitch, yaw), its rate and acceleration, as a motion
        reference unit reads them."""
        return np.zeros(6), np.zeros(6), np.zeros(6)

    def _create_visuals(self) -> None:
        """Create the visual-only crane bodies."""

    def _place_visuals(self) -> None:
        """Move the visual-only crane bodies to the current drive and ship state."""

    def _camera(self) -> tuple[list[float], list[float], list[float]]:
        raise NotImplementedError

    # -- episode ------------------------------------------------------------------------------
    def _reset_pendulum(
        self,
        tip: np.ndarray,
        tip_velocity: np.ndarray,
        length: float,
        sway_in: float,
        sway_out: float,
        payload_mass: float | None,
    ) -> SceneState:
        """Hang the payload at the given inertial sway angles (rad), at rest relative to its support.

        The cable joints' frame does not rotate during an episode; it is turned once, at reset, to
        the crane's heading, so that the two-revolute (universal) joint's singularity, where its
        axes align, lies at a horizontal cable across the boom plane rather than along it. The
        joint angles follow from the wanted inertial offset (eq. 2.1) in that frame.
        """
        require_range("cable_length", length, self.cable_length_min, self.cable_length_max)
        require_range("sway_in (deg)", np.degrees(sway_in), -89.0, 89.0)
        require_range("sway_out (deg)", np.degrees(sway_out), -89.0, 89.0)
        if payload_mass is not None:
            require_range("payload_mass", payload_mass, 0.0, None, low_inclusive=False)
            self.set_payload_mass(payload_mass)
        c = self.client
        heading = self._heading()
        offset = payload_offset_from_angles(sway_in, sway_out, length, heading_radial(heading))
        self._base_orientation = (0.0, 0.0, math.sin(heading / 2), math.cos(heading / 2))
        local = rot_z(heading).T @ offset
        q_in, q_out = sway_angles(local, np.array([1.0, 0.0, 0.0]))
        c.resetBasePositionAndOrientation(self.body, tip.tolist(), self._base_orientation)
        c.resetJointState(self.body, _CABLE_IN, q_in, 0.0)
        c.resetJointState(self.body, _CABLE_OUT, q_out, 0.0)
        c.resetJointState(self.body, _PAYLOAD, length, 0.0)
        self._hoist_velocity = float("nan")
        self._tip, self._tip_velocity = np.array(tip, dtype=float), np.array(tip_velocity, dtype=float)
        self._tip_backward_velocity = self._tip_velocity.copy()
        self._previous_relative_velocity = np.zeros(3)
        self.cable_length, self.hoist_rate, self.hoist_command = float(length), 0.0, 0.0
        self.drive_command = np.zeros(len(self.drives.position))
        self._external_force = np.zeros(3)
        self.state, self._relative_velocity = self._measure()
        if self.gui:
            self._place_visuals()
        return self.state

    def set_damping(self, damping: float) -> None:
        """The damping factor ``c`` (1/s) of the force ``-2 c m v`` (eqs. 2.2-2.3) from now on.

        The environments scale the config's factor per scenario (``damping_scale``): a plant whose
        damping differs from the one a model-based controller assumes."""
        require_range("damping", damping, 0.0, None)
        self.damping = float(damping)

    def set_payload_mass(self, mass: float) -> None:
        self.payload_mass = float(mass)
        self.client.changeDynamics(self.body, _PAYLOAD, mass=mass, localInertiaDiagonal=self._payload_inertia(mass))

    @staticmethod
    def _payload_inertia(mass: float) -> tuple[float, float, float]:
        # Point-like payload (section 2.1): a radius of gyration of 1 cm, negligible against L.
        return (mass * 1e-4,) * 3

    # -- stepping -------------------------------------------------------------------------
    def step(
        self, drive_rate_command: np.ndarray, hoist_rate: float = 0.0, external_force: np.ndarray | None = None
    ) -> SceneState:
        """Advance one control period with commanded drive rates and hoist rate (m/s, + pays out).

        ``external_force``: a force (N, inertial) on the payload's centre during this period, e.g. a
        wind gust; None is no force."""
        if self.state is None:
            raise RuntimeError("call reset(...) before step()")
        command = np.asarray(drive_rate_command, dtype=float)
        if command.shape != self.drives.rate.shape or not np.isfinite(command).all() or not math.isfinite(hoist_rate):
            raise ValueError(
                f"drive rate command must be {self.drives.rate.shape[0]} finite numbers and the hoist "
                f"rate finite, got {command.tolist()} and {hoist_rate}"
            )
        self.drive_command = command
        self.hoist_command = float(hoist_rate)
        self._external_force = np.zeros(3) if external_force is None else np.asarray(external_force, dtype=float)
        return self.advance()

    def _hoist_length_at_step_end(self) -> float:
        """The hoist pays out at the clipped commanded rate and stops at its length limits."""
        rate = min(max(self.hoist_command, -self.hoist_rate_max), self.hoist_rate_max)
        target = min(max(self.cable_length + rate * self.control_dt, self.cable_length_min), self.cable_length_max)
        self.hoist_rate = (target - self.cable_length) / self.control_dt  # lands on a length limit exactly
        return target

    def _piece_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """This scene's :func:`piece_matrices`."""
        return piece_matrices(self.pieces, self.physics_dt)

    def _call_start_times(self) -> np.ndarray:
        """Start time (s from the period's start) of each stepSimulation call, as a column."""
        times = [
            start + j * tau / calls
            for (start, (_, tau), calls) in zip(
                np.cumsum([0.0] + [tau for _, tau in self.pieces[:-1]]), self.pieces, self._calls_per_piece
            )
            for j in range(calls)
        ]
        return np.array(times)[:, None]

    def advance(self) -> SceneState:
        """Integrate one control period and measure the result (see the module docstring)."""
        dt, h, cid, body = self.control_dt, self.physics_dt, self._cid, self.body
        tip_before_end, tip_end, velocity_end = self._suspension_at_step_end()
        u_end = (tip_end - tip_before_end) / h
        relative = self._relative_velocity
        relative_slope = (relative - self._previous_relative_velocity) / dt
        gravities, forces = piece_forcing(
            self._forcing,
            self.substeps * h,
            (self._tip, self._tip_backward_velocity, tip_end, u_end),
            (relative, relative_slope),
            self.damping,
            self.payload_mass,
            self._external_force,
            self._gravity_vector,
        )
        gravities, forces = gravities.tolist(), forces.tolist()
        self.cable_length = self._hoist_length_at_step_end()
        self._set_hoist_velocity(self.hoist_rate)
        # Forces act at the payload's centre (no torque): its position at each call, extrapolated.
        times = self._call_times
        points = iter((self.state.payload_position + (relative + (0.5 * times) * relative_slope) * times).tolist())
        for (n, tau), calls, gravity, force in zip(self.pieces, self._calls_per_piece, gravities, forces):
            if self._set_piece_parameters:
                pybullet.setPhysicsEngineParameter(fixedTimeStep=tau, numSubSteps=n, physicsClientId=cid)
            pybullet.setGravity(*gravity, physicsClientId=cid)
            for _ in range(calls):
                pybullet.applyExternalForce(
                    body, _PAYLOAD, force, next(points), pybullet.WORLD_FRAME, physicsClientId=cid
                )
                pybullet.stepSimulation(physicsClientId=cid)
        # Move the (fixed) base along with the suspension point; the relative motion is unchanged.
        pybullet.resetBasePositionAndOrientation(body, tip_end.tolist(), self._base_orientation, physicsClientId=cid)
        self._tip, self._tip_velocity, self._tip_backward_velocity = tip_end, velocity_end, u_end
        self._previous_relative_velocity = self._relative_velocity
        self.t += dt
        self.state, self._relative_velocity = self._measure()
        if self.gui:
            self._place_visuals()
        return self.state

    def _set_hoist_velocity(self, velocity: float) -> None:
        """Command the hoist's velocity motor (only when the rate changes: the call costs)."""
        if velocity != self._hoist_velocity:
            pybullet.setJointMotorControl2(
                self.body,
                _PAYLOAD,
                pybullet.VELOCITY_CONTROL,
                targetVelocity=velocity,
                force=HOIST_FORCE,
                physicsClientId=self._cid,
            )
            self._hoist_velocity = velocity

    def measure(self) -> SceneState:
        """Inertial pendulation angles and rates (eq. 2.1) and the drive and platform states."""
        return self._measure()[0]

    def _measure(self) -> tuple[SceneState, np.ndarray]:
        """``measure()`` and the payload's velocity relative to the suspension point."""
        link = pybullet.getLinkState(self.body, _PAYLOAD, computeLinkVelocity=1, physicsClientId=self._cid)
        pos = np.array(link[0])
        relative_velocity = np.array(link[6])
        tip = self._tip
        offset = pos - tip
        length = math.sqrt(offset @ offset) if math.isfinite(sum(link[0])) else float("nan")
        diverged = not (math.isfinite(length) and math.isfinite(sum(link[6])))
        if diverged:
            mu_in = mu_out = rate_in = rate_out = float("nan")
        else:
            radial = heading_radial(self._heading())
            mu_in, mu_out = sway_angles(offset, radial)
            rate_in, rate_out = _sway_rates(offset, relative_velocity, radial)
        diverged = diverged or length > 1.5 * max(self.cable_length, 1e-6)
        platform_pose, platform_rate, platform_accel = self._platform_state()
        return SceneState(
            t=self.t,
            sway_in=mu_in,
            sway_out=mu_out,
            sway_in_rate=rate_in,
            sway_out_rate=rate_out,
            drive_position=self.drives.position.copy(),
            drive_rate=self.drives.rate.copy(),
            drive_saturated=self.drives.saturated.copy(),
            drive_saturation=self.drives.saturation.copy(),
            cable_length=length,
            suspension_point=tip.copy(),
            payload_position=pos,
            payload_velocity=relative_velocity + self._tip_velocity,
            platform_pose=platform_pose,
            platform_rate=platform_rate,
            platform_accel=platform_accel,
            diverged=bool(diverged),
        ), relative_velocity

    def payload_energy(self) -> float:
        """Kinetic plus potential energy of the payload (J) in the inertial frame, for conservation checks."""
        v = self.state.payload_velocity
        return (
            0.5 * self.payload_mass * float(v @ v) + self.payload_mass * self.gravity * self.state.payload_position[2]
        )

    def render_rgb(self, width: int = 320, height: int = 240) -> np.ndarray:
        """Headless TinyRenderer frame (H, W, 3) uint8 from the scene's camera."""
        self._place_visuals()
        eye, target, up = self._camera()
        c = self.client
        view = c.computeViewMatrix(eye, target, up)
        proj = c.computeProjectionMatrixFOV(fov=60.0, aspect=width / height, nearVal=0.05, farVal=1e4)
        _, _, rgba, _, _ = c.getCameraImage(width, height, view, proj, renderer=pybullet.ER_TINY_RENDERER)
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]

    def close(self) -> None:
        if getattr(self, "client", None) is not None:
            try:
                self.client.disconnect()
            except Exception:  # noqa: BLE001 - already disconnected, or pybullet torn down at exit
                pass
            self.client = None

    def __del__(self):
        self.close()


def control_pieces(substeps: int, physics_dt: float) -> list[tuple[int, float]]:
    """The (substeps, duration) of the constant-gravity pieces of one control period: two halves,
    or one piece when the period is a single substep (module docstring)."""
    first = substeps // 2 if substeps > 1 else 1
    return [(n, n * physics_dt) for n in (first, substeps - first) if n > 0]


def piece_matrices(pieces: list[tuple[int, float]], h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Constant matrices of the forcing: the two columns of ``A`` in ``accelerations = A @ [kick,
    moment]`` (one row per piece), ``B`` in the suspension-point velocity at each piece's
    mid-point ``= u_0 + B @ accelerations``, and the mid-point times (s from the period's start)
    as a column.

    ``A`` gives each piece the constant acceleration that reproduces the kick and moment of the
    substep second differences ``a_k = (x_{k+1} - 2 x_k + x_{k-1}) / h^2`` over the period: under
    semi-implicit Euler (v += h a_k, then x += h v) the n substeps see the kick
    ``h sum a_k = u_n - u_0`` and the end-position moment ``h^2 sum (n - k) a_k = dx - n h u_0``,
    with ``u_k = (x_k - x_{k-1}) / h`` the backward-difference velocities at the period's ends.
    Piece i of n_i substeps contributes ``n_i h a_i`` to the kick and ``w_i h^2 a_i`` to the moment.
    """
    n = sum(k for k, _ in pieces)
    durations = np.array([tau for _, tau in pieces])
    starts = np.concatenate([[0.0], np.cumsum(durations)[:-1]])
    if len(pieces) == 1:
        solve = np.array([[1.0 / (n * h), 0.0]])
    else:
        (n1, _), (n2, _) = pieces
        w1, w2 = n1 * n - n1 * (n1 - 1) / 2, n2 * (n2 + 1) / 2
        solve = np.linalg.inv(np.array([[n1 * h, n2 * h], [w1 * h * h, w2 * h * h]]))
    mid_velocity = np.tril(np.tile(durations, (len(durations), 1)), -1) + np.diag(0.5 * durations)
    return solve[:, :1], solve[:, 1:], mid_velocity, (starts + 0.5 * durations)[:, None]


def piece_forcing(
    forcing: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    period: float,
    tip: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    relative: tuple[np.ndarray, np.ndarray],
    damping: np.ndarray | float,
    mass: np.ndarray | float,
    external_force: np.ndarray,
    gravity_vector: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Each piece's gravity ``g - a_tip`` and force on the payload (damping plus external), shape
    ``(..., pieces, 3)``: the arithmetic of one control period (module docstring), for one scene
    (vectors of shape (3,), scalars) or a batch (a leading axis on every argument but ``forcing``,
    ``period`` and ``gravity_vector``; ``crane_rl.envs.batched`` steps them that way).

    ``forcing``: :func:`piece_matrices`; ``period``: substeps times the physics step; ``tip``: the
    suspension point's position at the period's start, its backward-difference velocity there, its
    position and backward-difference velocity at the end; ``relative``: the payload's velocity
    relative to the suspension point and its slope over the last control period. The damping force
    ``-2 c m v`` (eqs. 2.2-2.3) is evaluated at each piece's mid-point: the piece's own
    suspension-point velocity plus the relative velocity extrapolated linearly.
    """
    kick_column, moment_column, mid_velocity, mid_times = forcing
    start, u0, end, u_end = (np.asarray(x)[..., None, :] for x in tip)
    velocity, slope = (np.asarray(x)[..., None, :] for x in relative)
    accelerations = kick_column * (u_end - u0) + moment_column * (end - start - period * u0)
    v_mid = u0 + mid_velocity @ accelerations + velocity + mid_times * slope
    gain = (-2.0 * np.asarray(damping) * np.asarray(mass))[..., None, None]
    forces = gain * v_mid + np.asarray(external_force)[..., None, :]
    return -accelerations - gravity_vector, forces


def _bullet_steps_exactly(n: int, tau: float) -> bool:
    """Whether ``stepSimulation`` with ``fixedTimeStep=tau, numSubSteps=n`` runs exactly n substeps
    and leaves Bullet's time accumulator at zero, call after call.

    PyBullet passes (tau, n, tau / n) to btDiscreteDynamicsWorld::stepSimulation, which adds tau to
    an accumulator and takes int(accumulator / (tau / n)) substeps, clamped to n. For some rates
    (e.g. 810/30 Hz, 420/30 Hz) rounding makes that n - 1, and the clamp later loses a substep for
    good; the scene then steps one substep per call instead. (Doubles as in Bullet's build.)
    """
    fixed = tau / n
    steps = int(tau / fixed)
    return steps == n and tau - steps * fixed == 0.0


def _sway_rates(offset: np.ndarray, offset_rate: np.ndarray, radial: np.ndarray) -> tuple[float, float]:
    """Time derivatives of the inertial sway angles from the payload's relative velocity.

    Differentiates mu_in = atan2(d.e_r, -d_z) and mu_out = asin(d.e_t/|d|); the rotation of e_r
    itself (slewing) is left out on purpose: the rates describe the cable's swing in the
    current boom plane, which is what an encoder pair at the boom tip measures. (Scalar
    arithmetic: this runs every control step.)
    """
    rx, ry = float(radial[0]), float(radial[1])
    dx, dy, dz = offset.tolist()
    vx, vy, vz = offset_rate.tolist()
    dr, dt_ = dx * rx + dy * ry, dy * rx - dx * ry
    vr, vt = vx * rx + vy * ry, vy * rx - vx * ry
    horiz = dr * dr + dz * dz
    rate_in = (dr * vz - vr * dz) / horiz if horiz > 0 else 0.0
    length2 = dx * dx + dy * dy + dz * dz
    length = math.sqrt(length2)
    length_rate = (dx * vx + dy * vy + dz * vz) / length
    s = dt_ / length
    cos_out = math.sqrt(max(1.0 - s * s, 1e-12))
    rate_out = (vt / length - dt_ * length_rate / length2) / cos_out
    return rate_in, rate_out
