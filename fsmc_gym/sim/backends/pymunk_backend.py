"""The pymunk backend: the same true arm as a pymunk (Chipmunk2D) rigid-body simulation.

It keeps the contract of :mod:`fsmc_gym.sim.backends.base` and is an independent check on the
analytic backend (:mod:`fsmc_gym.sim.backends.analytic`): no equation of :mod:`fsmc_gym.sim.model` is
used to move the arm, only pymunk's bodies, pivot joints, gravity, torques and forces.
"""

from __future__ import annotations

import math

import pymunk

from fsmc_gym.sim.backends.base import DisturbanceFn, JointState
from fsmc_gym.sim.model import ArmParams

DEFAULT_SUBSTEPS = 2
"""pymunk steps per control period. In the paper scenario's 1 s free fall from its initial state
the joint angles stay within 1.8e-4 rad of the analytic backend with 1 substep, 4.5e-5 with 2
(second order in the step), and 4.5e-4 rad with 2 in a 1 s spin-up to 30 rad/s."""

DEFAULT_ITERATIONS = 10
"""Constraint-solver passes per pymunk step (pymunk's default; the two pivots converge in 3)."""

ERROR_BIAS = 0.0
"""``PivotJoint.error_bias``: the fraction of pivot separation left uncorrected after one second.
0 removes it all at each step; pymunk's default ``0.9 ** 60`` leaves millimetres of separation in
a fall and a first-order error (1.8e-2 rad after 1 s at 1 ms steps, against 1.8e-4)."""


def _check_positive_int(what: str, value) -> int:
    try:
        ok = not isinstance(value, bool) and int(value) == value and value >= 1
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"pymunk backend: {what} must be a positive integer, got {value!r}")
    return int(value)


class PymunkBackend:
    """The two-link arm of paper eq. 1, ``M q'' + V q' + G + J^T T_dx = u``, built from rigid bodies.

    The model:

    - **Bodies.** Link ``i`` is a dynamic body of mass ``m_i`` whose centre of mass lies
      ``params.r_i`` along the link from its proximal joint (default ``L_i``: the distal end,
      the paper's point mass), with moment of inertia ``I_i`` about that centre of mass. The
      body's local x axis points along the link; its origin is the centre of mass.
    - **Joints.** Link 1 is pinned to the static base at the origin and link 2 to link 1 at the
      elbow (``L1`` from the base along link 1) by :class:`pymunk.PivotJoint`. No shapes, so
      nothing collides. ``space.damping = 1`` (none), gravity ``(0, -g)``.
    - **Moment of inertia.** The paper's point masses have ``I_i = 0``, but a pymunk body needs a
      positive moment, so :meth:`reset` refuses ``I_i = 0``. Give both backends the same small
      positive ``I_i`` and they model the same arm (the analytic backend puts ``I_i`` in ``M(q)``
      exactly). We take each mass to be a uniform disc of radius ``rho`` = 2 cm,
      ``I_i = m_i rho^2 / 2``: it changes ``M(q)`` by about 0.03 % (``rho^2 / 2 L_i^2``) from the
      paper's point masses, and the agreement with the analytic backend does not depend on it
      (the same from ``rho`` = 1 mm to 10 cm), so there is no reason to take it larger.
    - **Torques.** At each pymunk step (pymunk clears force and torque after a step) joint 1's
      torque ``u1`` acts on link 1 from the base, joint 2's torque ``u2`` acts on link 2 and
      reacts on link 1: torques ``u1 - u2`` on link 1 and ``u2`` on link 2.
    - **Disturbance (docs/design.md, erratum E6).** ``T_dx = disturbance(t)`` is a task-space force that
      stands on the left of eq. 1 as ``J(q)^T T_dx``, i.e. it opposes ``u``: the force ``-T_dx``
      is applied at the end effector (link 2's distal end), which is exactly ``-J^T T_dx`` in
      joint torques. It is evaluated at each kick's time and configuration (mid-substep).

    Integration. Each control period is ``substeps`` pymunk steps of ``h = dt / substeps`` with
    the torque held (zero-order hold). A Chipmunk step drifts then kicks (``x += h v``, then
    ``v += h a(x)`` with the pivot impulses), which alone is first order. The bodies' positions
    are therefore kept half a substep behind the state: each kick then lands mid-substep, each
    period is position Verlet ``D(h/2) K(h) D(h) ... K(h) D(h/2)`` (second order, velocities
    synchronous at the period's ends, where the torque may jump) and the state is read back
    with the half drift added: ``q1 = angle1``, ``q2 = angle2 - angle1``, ``dq1 = omega1``,
    ``dq2 = omega2 - omega1``. :meth:`reset` builds a fresh :class:`pymunk.Space`, so an episode
    is bit-reproducible from its initial state and torque sequence, and each control period starts its
    pivots afresh (no impulse cached from the period before), so a copy or pickle of the backend, at any
    step, continues bitwise as the original does.

    Args:
        substeps: pymunk steps per control period (positive integer).
        iterations: ``space.iterations``, constraint-solver passes per step (positive integer).
    """

    name = "pymunk"
    compiled = False  # the envs call advance() between the compiled halves of a step

    def __init__(self, substeps: int = DEFAULT_SUBSTEPS, iterations: int = DEFAULT_ITERATIONS,
                 lag: float = 0.0, friction: tuple | None = None) -> None:
        """``friction = (coulomb, viscous, friction_speed, stiction, stribeck_speed)``
        (:attr:`fsmc_gym.sim.scenario.ActuatorConfig.friction`) opposes each joint's motion at every
        kick, with the relative speed the kick sees."""
        self.friction = friction
        self.substeps = _check_positive_int("substeps", substeps)
        self.iterations = _check_positive_int("iterations", iterations)
        if isinstance(lag, bool) or not (isinstance(lag, (int, float)) and math.isfinite(lag) and lag >= 0):
            raise ValueError(f"pymunk backend: the torque lag must be a finite time constant >= 0 s, got {lag!r}")
        self.lag = float(lag)
        self._u0 = (0.0, 0.0)
        self._kick_weights: dict = {}  # per control period: the lag's g(s) at each kick (mid-substep)
        self._space: pymunk.Space | None = None
        self._b1: pymunk.Body | None = None
        self._b2: pymunk.Body | None = None
        self._ee_local: tuple = (0.0, 0.0)
        self._anchors: tuple = ()
        self._joints: tuple = ()
        self._lag = 0.0  # how far (in time) the bodies' positions lag behind self._state
        self._state: JointState = (0.0, 0.0, 0.0, 0.0)

    def reset(self, params: ArmParams, state: JointState, torque: tuple = (0.0, 0.0)) -> None:
        """Build the space for the arm ``params`` at ``state``; ``torque`` is the applied torque now
        (where a torque lag starts from)."""
        self._u0 = (float(torque[0]), float(torque[1]))
        L1, L2, m1, m2, g, I1, I2, r1, r2 = params.floats()
        for link, moment in ((1, I1), (2, I2)):
            if not moment > 0.0:
                raise ValueError(
                    f"pymunk backend: pymunk needs a positive link moment of inertia, got I{link} = "
                    f"{moment!r} for link {link}; give both backends a small positive I{link} "
                    f"(e.g. m{link} rho^2 / 2 for a disc of radius rho)"
                )
        q1, q2, w1, w2 = (float(v) for v in state)
        c1, s1 = math.cos(q1), math.sin(q1)
        c12, s12 = math.cos(q1 + q2), math.sin(q1 + q2)
        w12 = w1 + w2

        space = pymunk.Space()
        space.gravity = (0.0, -g)
        space.damping = 1.0
        space.iterations = self.iterations

        b1 = pymunk.Body(m1, I1)
        b1.position = (r1 * c1, r1 * s1)
        b1.angle = q1
        b1.velocity = (-r1 * s1 * w1, r1 * c1 * w1)
        b1.angular_velocity = w1

        b2 = pymunk.Body(m2, I2)
        b2.position = (L1 * c1 + r2 * c12, L1 * s1 + r2 * s12)
        b2.angle = q1 + q2
        b2.velocity = (-L1 * s1 * w1 - r2 * s12 * w12, L1 * c1 * w1 + r2 * c12 * w12)
        b2.angular_velocity = w12

        space.add(b1, b2)
        self._space, self._b1, self._b2 = space, b1, b2
        self._anchors = ((-r1, 0.0), (L1 - r1, 0.0), (-r2, 0.0))
        self._joints = ()
        self._new_joints()
        self._ee_local = (L2 - r2, 0.0)
        self._lag = 0.0
        self._state = (q1, q2, w1, w2)

    def _new_joints(self) -> None:
        """The two pivots made anew (their solver's cached impulses at zero): called at each control
        period's start, so that a period depends on the bodies' state alone. Chipmunk warm-starts a
        constraint from the impulse it accumulated in the step before, which pymunk neither exposes nor
        copies: without this, a ``deepcopy`` or pickle of the env continued 1e-11 rad away from the original."""
        space, b1, b2 = self._space, self._b1, self._b2
        base_anchor, elbow_anchor, link2_anchor = self._anchors
        if self._joints:
            space.remove(*self._joints)
        base = pymunk.PivotJoint(space.static_body, b1, (0.0, 0.0), base_anchor)
        elbow = pymunk.PivotJoint(b1, b2, elbow_anchor, link2_anchor)
        base.collide_bodies = elbow.collide_bodies = False
        base.error_bias = elbow.error_bias = ERROR_BIAS
        space.add(base, elbow)
        self._joints = (base, elbow)

    @property
    def state(self) -> JointState:
        return self._state

    force_at_end = None  # the kicks see the disturbance mid-substep only

    def advance(self, torque: tuple, t: float, dt: float, disturbance: DisturbanceFn,
                force_at_start: tuple | None = None, t_end: float | None = None) -> JointState:
        space, b1, b2 = self._space, self._b1, self._b2
        if space is None:
            raise RuntimeError("pymunk backend: call reset() before advance()")
        u1, u2 = float(torque[0]), float(torque[1])
        tau1, tau2 = u1 - u2, u2
        lee = self._ee_local[0]
        n = self.substeps
        h = dt / n
        half = 0.5 * h
        kicks = None
        if self.lag:  # torque: the applied torque at the end; each kick sees the lag's torque at its time
            kicks = self._kick_weights.get(dt)
            if kicks is None:
                full = -math.expm1(-dt / self.lag)
                kicks = self._kick_weights[dt] = [-math.expm1(-(k + 0.5) * h / self.lag) / full for k in range(n)]
            p1, p2 = self._u0
            self._u0 = (u1, u2)
        # Position Verlet on Chipmunk's drift-then-kick step: the bodies' positions are kept half
        # a substep behind the state (``_lag``), so that every kick lands mid-substep.
        if self._lag != half:
            self._drift(self._lag - half)
            self._lag = half
        self._new_joints()
        step = space.step
        for k in range(n):
            if kicks is not None:
                g = kicks[k]
                k1, k2 = p1 + (u1 - p1) * g, p2 + (u2 - p2) * g
                tau1, tau2 = k1 - k2, k2
            if self.friction is not None:  # the joints' friction at the joint speeds now
                (c1, c2), (v1, v2), speed, (s1, s2), stribeck = self.friction
                w1, w12 = b1.angular_velocity, b2.angular_velocity - b1.angular_velocity
                r1 = (c1 + s1 * math.exp(-(w1 / stribeck) ** 2)) * math.tanh(w1 / speed) + v1 * w1
                r2 = (c2 + s2 * math.exp(-(w12 / stribeck) ** 2)) * math.tanh(w12 / speed) + v2 * w12
                j1, j2 = (k1, k2) if kicks is not None else (u1, u2)
                tau1, tau2 = (j1 - r1) - (j2 - r2), j2 - r2
            b1.torque = tau1
            fx, fy = disturbance(t + (k + 0.5) * h)
            if fx or fy:
                # -T_dx at the end effector: the -J^T T_dx of eq. 1 (E6), with the lever arm of
                # the configuration the kick sees (after this step's drift).
                fx, fy = -float(fx), -float(fy)
                a2 = b2.angle + h * b2.angular_velocity
                b2.force = (fx, fy)
                b2.torque = tau2 + lee * (math.cos(a2) * fy - math.sin(a2) * fx)
            else:
                b2.torque = tau2
            step(h)
        w1, w2 = b1.angular_velocity, b2.angular_velocity
        a1 = b1.angle + half * w1
        a2 = b2.angle + half * w2
        self._state = (float(a1), float(a2 - a1), float(w1), float(w2 - w1))
        return self._state

    def _drift(self, tau: float) -> None:
        """Move both bodies along their velocities for ``tau`` seconds, as Chipmunk's drift does."""
        for b in (self._b1, self._b2):
            (x, y), (vx, vy) = b.position, b.velocity
            b.position = (x + tau * vx, y + tau * vy)
            b.angle = b.angle + tau * b.angular_velocity
