"""The contract every simulation backend keeps.

A backend owns the true arm's joint state and advances it over one control period with the
joint torque ``u`` held constant (zero-order hold). The task-space disturbance ``T_dx(t)``
(DESIGN erratum E6) is given as a callable of time returning ``(fx, fy)`` in newtons; a backend
maps it to joint torques with the true Jacobian, ``T_d = J(q)^T T_dx``, at each evaluation.
"""

from __future__ import annotations

from typing import Callable, Protocol

from fsmc_gym.model import ArmParams

DisturbanceFn = Callable[[float], tuple]
"""``T_dx(t) -> (fx, fy)`` [N]: the task-space disturbance at time ``t`` [s]."""

JointState = tuple
"""``(q1, q2, dq1, dq2)`` as plain floats [rad, rad/s]."""


class Backend(Protocol):
    """A simulator of the true arm. ``substeps`` integration steps make one control period."""

    name: str
    substeps: int

    def reset(self, params: ArmParams, state: JointState) -> None:
        """Rebuild the simulation for the arm ``params`` at joint state ``state``."""

    def advance(self, torque: tuple, t: float, dt: float, disturbance: DisturbanceFn,
                force_at_start: tuple | None = None) -> JointState:
        """Hold ``torque`` (N m, joint 1 and 2) over ``[t, t + dt]`` and return the new state.

        ``force_at_start`` is ``disturbance(t)`` when the caller has it already (a backend may use it
        instead of evaluating the disturbance at ``t`` again)."""

    @property
    def state(self) -> JointState:
        """The current joint state ``(q1, q2, dq1, dq2)``."""
