"""The observation: one flat float64 vector with named slices, and the one helper that unpacks it.

=====  =========  ======  ==================================================================
index  name       unit    meaning
=====  =========  ======  ==================================================================
0-1    q          rad     joint angles (q1 from the base x axis, q2 relative to link 1)
2-3    dq         rad/s   joint velocities
4-5    x          m       measured end-effector position X (base frame)
6-7    dx         m/s     measured end-effector velocity X'
8-9    e          m       tracking error e = X - X_d (paper eq. 14)
10-11  de         m/s     e' = X' - X_d'
12-13  x_ref      m       reference X_d(t)
14-15  dx_ref     m/s     X_d'(t)
16-17  ddx_ref    m/s^2   X_d''(t)
18-19  torque     N m     the joint torque applied over the previous control period
20     t          s       time since the start of the episode
=====  =========  ======  ==================================================================

Classical agents read the observation through :func:`unpack` exactly as a learned one sees it.
"""

from __future__ import annotations

import numpy as np

OBS_FIELDS: tuple[tuple[str, int], ...] = (
    ("q", 2), ("dq", 2), ("x", 2), ("dx", 2), ("e", 2), ("de", 2),
    ("x_ref", 2), ("dx_ref", 2), ("ddx_ref", 2), ("torque", 2), ("t", 1),
)


def _slices() -> dict[str, slice]:
    out, start = {}, 0
    for name, size in OBS_FIELDS:
        out[name] = slice(start, start + size)
        start += size
    return out


OBS_SLICES: dict[str, slice] = _slices()
OBS_SIZE: int = sum(size for _, size in OBS_FIELDS)


def unpack(obs: np.ndarray) -> dict[str, np.ndarray]:
    """Views of ``obs`` (shape ``(..., OBS_SIZE)``) by name; ``t`` keeps a trailing axis of 1."""
    obs = np.asarray(obs)
    if obs.shape[-1] != OBS_SIZE:
        raise ValueError(f"observation has {obs.shape[-1]} entries on its last axis, expected {OBS_SIZE}")
    return {name: obs[..., sl] for name, sl in OBS_SLICES.items()}
