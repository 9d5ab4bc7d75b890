"""Rigid-body equations against analytic solutions.

Integration: fixed-step RK4 (error O(dt^4)); tolerances below are a few
orders above the measured truncation error at the chosen steps and far below
any modelling effect (e.g. 1e-8 relative energy drift over 200 s).
"""

import math

import numpy as np
import pytest

from helidyn.integrate.rk4 import rk4
from helidyn.model.rigid_body import RigidBody, dcm_body_to_ned, euler_from_quat, inertia_tensor

G = 32.17405


def _energy_momentum(body, x):
    w = x[3:6]
    h_body = body.inertia @ w
    c = dcm_body_to_ned(*(x[6:10] / np.linalg.norm(x[6:10])))
    return 0.5 * w @ h_body, c @ h_body


def test_torque_free_symmetric_top_precession():
    it, ia = 100.0, 40.0
    body = RigidBody(10.0, inertia_tensor(it, it, ia), g=0.0)
    w3, w0 = 5.0, 0.3
    x0 = RigidBody.state(p=w0, r=w3)
    res = rk4(lambda t, x, u: body.derivatives(t, x), x0, 20.0, 1e-3)
    assert res.success
    lam = (ia - it) / it * w3  # body-frame precession rate of the rate vector
    # Euler's equations: p' = -lam q, q' = lam p  ->  p = w0 cos(lam t), q = w0 sin(lam t)
    assert np.allclose(res.x[:, 3], w0 * np.cos(lam * res.t), atol=1e-9)
    assert np.allclose(res.x[:, 4], w0 * np.sin(lam * res.t), atol=1e-9)
    assert np.allclose(res.x[:, 5], w3, atol=1e-12)


def test_asymmetric_body_conserves_energy_and_angular_momentum():
    inertia = inertia_tensor(2700.0, 12800.0, 10800.0, ixz=950.0)
    body = RigidBody(250.0, inertia, g=0.0)
    x0 = RigidBody.state(p=0.8, q=0.3, r=-0.5, phi=0.2, theta=0.4, psi=1.0)
    res = rk4(lambda t, x, u: body.derivatives(t, x), x0, 200.0, 2e-3)
    e0, h0 = _energy_momentum(body, res.x[0])
    drift_e = max(abs(_energy_momentum(body, x)[0] - e0) for x in res.x[::500]) / e0
    drift_h = max(np.linalg.norm(_energy_momentum(body, x)[1] - h0) for x in res.x[::500]) / np.linalg.norm(h0)
    assert drift_e < 1e-8
    assert drift_h < 1e-8
    assert np.max(np.abs(np.linalg.norm(res.x[:, 6:10], axis=1) - 1.0)) < 1e-10


def test_uniform_gravity_drop():
    body = RigidBody(100.0, inertia_tensor(1.0, 1.0, 1.0), g=G)
    x0 = RigidBody.state(u=50.0)
    res = rk4(lambda t, x, u: body.derivatives(t, x), x0, 5.0, 0.01)
    t = res.t
    assert np.allclose(res.x[:, 2], G * t, atol=1e-9)  # w = g t
    assert np.allclose(res.x[:, 12], 0.5 * G * t**2, atol=1e-8)  # z_d = g t^2 / 2
    assert np.allclose(res.x[:, 10], 50.0 * t, atol=1e-9)


def test_constant_moment_spin_up_and_no_singularity_at_90_deg_pitch():
    iyy = 12800.0
    m = 3200.0  # lb ft -> q_dot = 0.25 rad/s^2
    body = RigidBody(250.0, inertia_tensor(2700.0, iyy, 10800.0), loads=lambda t, x: (0, 0, 0, 0, m, 0), g=0.0)
    res = rk4(lambda t, x, u: body.derivatives(t, x), RigidBody.state(), 6.0, 1e-3)
    t = res.t
    assert np.allclose(res.x[:, 4], m / iyy * t, atol=1e-10)
    # theta = a t^2/2 passes 90 deg at t = sqrt(pi/a) = 3.54 s; the quaternion stays exact
    expected = 0.5 * m / iyy * t**2
    q = res.x[:, 6:10]
    assert np.allclose(q[:, 0], np.cos(expected / 2), atol=1e-8)
    assert np.allclose(q[:, 2], np.sin(expected / 2), atol=1e-8)
    k = np.searchsorted(t, 2.0)
    assert euler_from_quat(*q[k])[1] == pytest.approx(expected[k], abs=1e-8)


def test_euler_quaternion_round_trip():
    rng = np.random.default_rng(1)
    from helidyn.model.rigid_body import quat_from_euler

    for _ in range(200):
        phi, psi = rng.uniform(-math.pi + 1e-6, math.pi - 1e-6, 2)
        theta = rng.uniform(-math.pi / 2 + 1e-6, math.pi / 2 - 1e-6)
        assert np.allclose(euler_from_quat(*quat_from_euler(phi, theta, psi)), (phi, theta, psi), atol=1e-9)


def test_bad_body():
    with pytest.raises(ValueError, match="positive definite"):
        RigidBody(1.0, inertia_tensor(1.0, 1.0, 1.0, ixz=2.0))
