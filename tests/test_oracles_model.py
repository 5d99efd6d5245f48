"""The arm's mathematics against DESIGN section 1's closed forms, where the other tests leave a gap (issue 12)."""

import numpy as np

from fsmc_gym.model import ArmParams, coriolis_matrix, joint_acceleration, mass_matrix, velocity_terms

ARM = ArmParams(1.0, 0.8, 10.0, 8.0, 9.8)


def test_no_disturbance_means_a_zero_force_and_a_force_maps_through_the_jacobian_transpose():
    """``M q'' + V q' + G + J^T T_dx = u`` (E6): without ``T_dx`` the acceleration is that of a zero force;
    with ``T_dx = (1, 0)`` N it changes by ``-M^-1 J^T (1, 0)``, ``J^T (1, 0) = (-L1 s1 - L2 s12, -L2 s12)``."""
    q, dq, u = np.array([0.4, 1.1]), np.array([0.5, -0.7]), np.array([120.0, 30.0])
    free = joint_acceleration(ARM, q, dq, u)
    np.testing.assert_array_equal(free, joint_acceleration(ARM, q, dq, u, disturbance=(0.0, 0.0)))
    s1, s12 = np.sin(q[0]), np.sin(q[0] + q[1])
    jt = np.array([-ARM.L1 * s1 - ARM.L2 * s12, -ARM.L2 * s12])
    pushed = joint_acceleration(ARM, q, dq, u, disturbance=(1.0, 0.0))
    np.testing.assert_allclose(pushed - free, -np.linalg.solve(mass_matrix(ARM, q), jt), rtol=1e-10)


def test_coriolis_matrix_at_rest_in_joint_one():
    """``C = h [[-q2', -(q1' + q2')], [q1', 0]]``, ``h = m2 L1 L2 sin q2``: finite and exact at ``q1' = 0``."""
    q, dq = np.array([0.3, 0.9]), np.array([0.0, 2.0])
    h = ARM.m2 * ARM.L1 * ARM.L2 * np.sin(q[1])
    with np.errstate(all="raise"):  # no division by the zero speed anywhere
        c = coriolis_matrix(ARM, q, dq)
    np.testing.assert_allclose(c, h * np.array([[-2.0, -2.0], [0.0, 0.0]]), rtol=1e-12,
                               atol=1e-12)
    np.testing.assert_allclose(coriolis_matrix(ARM, q, dq) @ dq, velocity_terms(ARM, q, dq), rtol=1e-12)


def test_coriolis_matrix_batched_has_one_matrix_per_state():
    rng = np.random.default_rng(0)
    q, dq = rng.uniform(0.2, 2.5, (5, 2)), rng.uniform(-2, 2, (5, 2))
    c = coriolis_matrix(ARM, q, dq)
    assert c.shape == (5, 2, 2) and np.all(c[:, 1, 1] == 0.0)
    for k in range(5):
        np.testing.assert_allclose(c[k], coriolis_matrix(ARM, q[k], dq[k]), rtol=1e-14)
