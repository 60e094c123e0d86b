"""Shared PyBullet machinery for crane scenes: a driven kinematic chain carrying a cable pendulum.

Every scene is one PyBullet multibody whose joints fall into three groups:

* driven joints (ship motion platform, crane drives, hoist), all under POSITION_CONTROL with
  target positions *and* velocities every physics substep (DESIGN section 10: this is what
  keeps the prescribed motion exact without exciting the solver);
* two free revolute cable joints reproducing the thesis's angle sequence (Fig. 2.1: in-plane
  about the axis normal to the boom plane, then out-of-plane about the new radial axis) whose
  default motors are switched off;
* the payload, a point-like mass at the end of a prismatic hoist joint (the inextensible,
  massless cable of section 2.1: the rigid link has no mass and the payload's own inertia is
  negligible).

Damping is the thesis's combined friction/air term (eqs. 2.2-2.3): a force ``-2 c m v`` on the
payload, with ``v`` its *absolute* velocity and ``c`` the damping factor. Bullet's default link
damping (0.04, velocity-dependent and quadratic) is switched off, as is joint damping.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pybullet
from pybullet_utils import bullet_client

from crane_rl.actuators import RateLimitedDrives
from crane_rl.kinematics import heading_radial, payload_offset_from_angles, sway_angles
from crane_rl.validation import require_range
from crane_rl.validation import require_divides

# Drives and platform are stiff position servos: their force limit is far above any load the
# pendulum can exert, so they follow their targets exactly (the thesis's "strong enough" drives).
DRIVE_FORCE = 1e12


@dataclass
class LinkSpec:
    """One link of the scene's multibody, attached to ``parent`` by a joint (PyBullet frames)."""

    name: str
    parent: str | None
    joint_type: int
    axis: tuple[float, float, float]
    position: tuple[float, float, float]
    mass: float
    inertia: tuple[float, float, float]
    visual: int = -1


@dataclass
class SceneState:
    """What the scene measured at the end of a control step (SI units, radians)."""

    t: float
    sway_in: float
    sway_out: float
    sway_in_rate: float
    sway_out_rate: float
    drive_position: np.ndarray
    drive_rate: np.ndarray
    drive_saturated: np.ndarray
    cable_length: float
    suspension_point: np.ndarray
    payload_position: np.ndarray
    payload_velocity: np.ndarray
    platform_pose: np.ndarray = field(default_factory=lambda: np.zeros(6))
    platform_rate: np.ndarray = field(default_factory=lambda: np.zeros(6))
    platform_accel: np.ndarray = field(default_factory=lambda: np.zeros(6))
    diverged: bool = False


class CraneScene:
    """Base class: builds the multibody from ``LinkSpec``s and steps it at the control rate.

    Subclasses define the chain (``_link_specs``), which joints are driven and how their targets
    come about, and the radial reference link that defines the in-plane direction.
    """

    #: name of the first cable link: its frame origin is the suspension point
    cable_link: str = "cable_in"

    #: name of the link that carries the cable (boom or trolley)
    cable_parent: str

    def __init__(self, physics_hz: float, control_hz: float, damping: float, payload_mass: float,
                 hoist_limits: tuple[float, float, float], drives: RateLimitedDrives | None = None,
                 solver_iterations: int = 10, gravity: float = 9.81, gui: bool = False):
        self.substeps = require_divides(physics_hz, control_hz)
        self.physics_dt = 1.0 / physics_hz
        self.control_dt = 1.0 / control_hz
        self.damping = float(damping)
        self.gravity = float(gravity)
        self.gui = gui
        self.client = bullet_client.BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)
        self.client.setPhysicsEngineParameter(
            fixedTimeStep=self.physics_dt, numSolverIterations=int(solver_iterations), numSubSteps=0,
            deterministicOverlappingPairs=1,
        )
        self.client.setGravity(0.0, 0.0, -self.gravity)
        specs = self._link_specs()
        self.body, self.link_index = self._build(specs)
        self.payload = self.link_index["payload"]
        self.payload_mass = float(payload_mass)
        self.drives = drives
        self._substep_fractions = np.arange(1, self.substeps + 1) / self.substeps
        self.hoist_rate_max, self.cable_length_min, self.cable_length_max = map(float, hoist_limits)
        self.cable_length = self.cable_length_min
        self.hoist_rate = 0.0
        self.hoist_command = 0.0
        self.drive_command = np.zeros(0)
        self.t = 0.0
        self.external_force = np.zeros(3)
        self.state: SceneState | None = None

    # -- construction -------------------------------------------------------------------------
    def _link_specs(self) -> list[LinkSpec]:
        raise NotImplementedError

    def _build(self, specs: list[LinkSpec]) -> tuple[int, dict[str, int]]:
        c = self.client
        index = {spec.name: i for i, spec in enumerate(specs)}
        body = c.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=-1,
            baseVisualShapeIndex=self._base_visual(),
            basePosition=[0.0, 0.0, 0.0],
            linkMasses=[s.mass for s in specs],
            linkCollisionShapeIndices=[-1] * len(specs),
            linkVisualShapeIndices=[s.visual for s in specs],
            linkPositions=[s.position for s in specs],
            linkOrientations=[[0.0, 0.0, 0.0, 1.0]] * len(specs),
            linkInertialFramePositions=[[0.0, 0.0, 0.0]] * len(specs),
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]] * len(specs),
            linkParentIndices=[0 if s.parent is None else index[s.parent] + 1 for s in specs],
            linkJointTypes=[s.joint_type for s in specs],
            linkJointAxis=[s.axis for s in specs],
        )
        if body < 0:
            raise RuntimeError("PyBullet refused to create the crane multibody")
        c.changeDynamics(body, -1, linearDamping=0.0, angularDamping=0.0)
        for spec in specs:
            c.changeDynamics(body, index[spec.name], mass=spec.mass, localInertiaDiagonal=spec.inertia,
                             linearDamping=0.0, angularDamping=0.0, jointDamping=0.0)
        cable = [index["cable_in"], index["cable_out"]]
        c.setJointMotorControlArray(body, cable, pybullet.VELOCITY_CONTROL, targetVelocities=[0.0, 0.0],
                                    forces=[0.0, 0.0])
        return body, index

    def _base_visual(self) -> int:
        return -1

    # -- subclasses -------------------------------------------------------------------------
    def _driven_targets(self) -> tuple[list[int], np.ndarray, np.ndarray]:
        """Joint ids and per-substep (position, velocity) targets for the coming control step."""
        raise NotImplementedError

    def _platform_state(self, joints: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ship (sway, surge, heave, roll, pitch, yaw), its rate and acceleration, as a motion
        reference unit reads them."""
        return np.zeros(6), np.zeros(6), np.zeros(6)

    def _heading(self, joint_positions: list[float]) -> float:
        """Inertial heading (rad, from x towards y) of the vertical plane that defines "in-plane"."""
        raise NotImplementedError

    # -- stepping -------------------------------------------------------------------------
    def _reset_cable(self, length: float, sway_in: float, sway_out: float, payload_mass: float | None) -> None:
        """Hang the payload at the given inertial sway angles (rad), at rest relative to its support.

        Cable joint angles are relative to the cable's parent link (the luffed, rolled boom or the
        trolley): express the wanted inertial offset (eq. 2.1) in that frame and read the joint
        angles off it, which follow the same sequence.
        """
        require_range("cable_length", length, self.cable_length_min, self.cable_length_max)
        require_range("sway_in (deg)", np.degrees(sway_in), -89.0, 89.0)
        require_range("sway_out (deg)", np.degrees(sway_out), -89.0, 89.0)
        if payload_mass is not None:
            require_range("payload_mass", payload_mass, 0.0, None, low_inclusive=False)
            self.set_payload_mass(payload_mass)
        c, li = self.client, self.link_index
        parent = c.getLinkState(self.body, li[self.cable_parent], computeForwardKinematics=1)
        parent_rotation = np.array(c.getMatrixFromQuaternion(parent[5])).reshape(3, 3)
        joints = c.getJointStates(self.body, range(c.getNumJoints(self.body)))
        radial = heading_radial(self._heading([js[0] for js in joints]))
        offset = payload_offset_from_angles(sway_in, sway_out, length, radial)
        q_in, q_out = sway_angles(parent_rotation.T @ offset, np.array([1.0, 0.0, 0.0]))
        c.resetJointState(self.body, li["cable_in"], q_in, 0.0)
        c.resetJointState(self.body, li["cable_out"], q_out, 0.0)
        c.resetJointState(self.body, self.payload, length, 0.0)
        self.cable_length, self.hoist_rate, self.hoist_command = float(length), 0.0, 0.0
        self.drive_command = np.zeros(len(self.drives.position))
        self.external_force = np.zeros(3)

    def step(self, drive_rate_command: np.ndarray, hoist_rate: float = 0.0) -> SceneState:
        """Advance one control period with commanded drive rates and hoist rate (m/s, + pays out)."""
        if self.state is None:
            raise RuntimeError("call reset(...) before step()")
        self.drive_command = np.asarray(drive_rate_command, dtype=float)
        self.hoist_command = float(hoist_rate)
        return self.advance()

    def _hoist_targets(self) -> tuple[np.ndarray, np.ndarray]:
        """Cable length and rate at each substep: the hoist pays out at the clipped commanded rate."""
        rate = float(np.clip(self.hoist_command, -self.hoist_rate_max, self.hoist_rate_max))
        lengths = np.clip(self.cable_length + rate * self.control_dt * self._substep_fractions,
                          self.cable_length_min, self.cable_length_max)
        at_stop = (lengths <= self.cable_length_min) | (lengths >= self.cable_length_max)
        rates = np.where(at_stop, 0.0, rate)
        self.cable_length, self.hoist_rate = float(lengths[-1]), float(rates[-1])
        return lengths, rates

    def set_payload_mass(self, mass: float) -> None:
        self.payload_mass = float(mass)
        self.client.changeDynamics(self.body, self.payload, mass=mass,
                                   localInertiaDiagonal=self._payload_inertia(mass))

    @staticmethod
    def _payload_inertia(mass: float) -> tuple[float, float, float]:
        # Point-like payload (section 2.1): a radius of gyration of 1 cm, negligible against L.
        return (mass * 1e-4,) * 3

    def advance(self) -> SceneState:
        """Run the physics substeps of one control period and measure the result."""
        c, body, payload = self.client, self.body, self.payload
        joint_ids, positions, velocities = self._driven_targets()
        n_joints = len(joint_ids)
        forces = [DRIVE_FORCE] * n_joints
        gains = [1.0] * n_joints
        damping_gain = -2.0 * self.damping * self.payload_mass
        extra = self.external_force
        for k in range(self.substeps):
            c.setJointMotorControlArray(body, joint_ids, pybullet.POSITION_CONTROL,
                                        targetPositions=positions[k], targetVelocities=velocities[k],
                                        forces=forces, positionGains=gains, velocityGains=gains)
            link = c.getLinkState(body, payload, computeLinkVelocity=1)
            v = link[6]
            c.applyExternalForce(body, payload,
                                 [damping_gain * v[0] + extra[0], damping_gain * v[1] + extra[1],
                                  damping_gain * v[2] + extra[2]],
                                 link[0], pybullet.WORLD_FRAME)
            c.stepSimulation()
        self.t += self.control_dt
        self.state = self.measure()
        return self.state

    def measure(self) -> SceneState:
        """Inertial pendulation angles and rates (eq. 2.1) and the drive and platform states."""
        c, body = self.client, self.body
        tip_ls, payload_ls = c.getLinkStates(body, [self.link_index[self.cable_link], self.payload],
                                             computeLinkVelocity=1)
        tip, tip_vel = np.array(tip_ls[4]), np.array(tip_ls[6])
        pos, vel = np.array(payload_ls[0]), np.array(payload_ls[6])
        joints = c.getJointStates(body, range(c.getNumJoints(body)))
        joint_positions = [js[0] for js in joints]
        radial = heading_radial(self._heading(joint_positions))
        offset, offset_rate = pos - tip, vel - tip_vel
        diverged = not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel)))
        if diverged:
            mu_in = mu_out = rate_in = rate_out = float("nan")
        else:
            mu_in, mu_out = sway_angles(offset, radial)
            rate_in, rate_out = _sway_rates(offset, offset_rate, radial)
        cable_length = joints[self.payload][0]
        diverged |= not np.isfinite(cable_length) or np.linalg.norm(offset) > 1.5 * max(cable_length, 1e-6)
        drive_ids = self._drive_joint_ids()
        platform_pose, platform_rate, platform_accel = self._platform_state(joints)
        return SceneState(
            t=self.t, sway_in=mu_in, sway_out=mu_out, sway_in_rate=rate_in, sway_out_rate=rate_out,
            drive_position=np.array([joints[i][0] for i in drive_ids]),
            drive_rate=self.drives.rate.copy(),  # the drive model's rate; joint rates carry solver noise
            drive_saturated=self.drives.saturated.copy(),
            cable_length=float(cable_length), suspension_point=tip, payload_position=pos,
            payload_velocity=vel, platform_pose=platform_pose, platform_rate=platform_rate,
            platform_accel=platform_accel, diverged=bool(diverged),
        )

    def _drive_joint_ids(self) -> list[int]:
        raise NotImplementedError

    def payload_energy(self) -> float:
        """Kinetic plus potential energy of the payload (J), for conservation checks."""
        link = self.client.getLinkState(self.body, self.payload, computeLinkVelocity=1)
        v = np.array(link[6])
        return 0.5 * self.payload_mass * float(v @ v) + self.payload_mass * self.gravity * link[0][2]

    def render_rgb(self, width: int = 320, height: int = 240) -> np.ndarray:
        """Headless TinyRenderer frame (H, W, 3) uint8 from the scene's camera."""
        eye, target, up = self._camera()
        c = self.client
        view = c.computeViewMatrix(eye, target, up)
        proj = c.computeProjectionMatrixFOV(fov=60.0, aspect=width / height, nearVal=0.05, farVal=1e4)
        _, _, rgba, _, _ = c.getCameraImage(width, height, view, proj, renderer=pybullet.ER_TINY_RENDERER)
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]

    def _camera(self) -> tuple[list[float], list[float], list[float]]:
        raise NotImplementedError

    def close(self) -> None:
        if getattr(self, "client", None) is not None:
            try:
                self.client.disconnect()
            except pybullet.error:
                pass
            self.client = None

    def __del__(self):
        self.close()


def _sway_rates(offset: np.ndarray, offset_rate: np.ndarray, radial: np.ndarray) -> tuple[float, float]:
    """Time derivatives of the inertial sway angles from the payload's relative velocity.

    Differentiates mu_in = atan2(d.e_r, -d_z) and mu_out = asin(d.e_t/|d|); the rotation of e_r
    itself (slewing) is left out on purpose: the rates describe the cable's swing in the
    current boom plane, which is what an encoder pair at the boom tip measures.
    """
    e_r = radial
    e_t = np.array([-e_r[1], e_r[0], 0.0])
    dr, dt_, dz = offset @ e_r, offset @ e_t, offset[2]
    vr, vt, vz = offset_rate @ e_r, offset_rate @ e_t, offset_rate[2]
    horiz = dr * dr + dz * dz
    rate_in = (vr * (-dz) - dr * (-vz)) / horiz if horiz > 0 else 0.0
    length2 = float(offset @ offset)
    length = np.sqrt(length2)
    length_rate = float(offset @ offset_rate) / length
    s = dt_ / length
    cos_out = np.sqrt(max(1.0 - s * s, 1e-12))
    rate_out = (vt / length - dt_ * length_rate / length2) / cos_out
    return float(rate_in), float(rate_out)
