"""Six-degree-of-freedom flat-Earth rigid-body equations (App. I, eq. set of model-notes 8.1).

Usable for any body: give mass, the inertia tensor, and body-axis forces and
moments (gravity is added here from the attitude).  The attitude is a unit
quaternion ``(q0, q1, q2, q3)`` (scalar first, body-to-NED rotation), so the
equations have no singularity at theta = +-90 deg; Euler angles are for input
and output only.  Position is in a local North-East-Down frame.

Rigid-body state (13): ``u v w`` body velocity (ft/s, relative to the Earth),
``p q r`` body rates (rad/s), ``q0..q3`` attitude quaternion, ``x_n y_e z_d``
NED position (ft).  The helicopter state vector starts with these 13, in this
order (:mod:`helidyn.model.state`).
"""
from __future__ import annotations

import math

import numpy as np

from helidyn._jit import njit

NRB = 13
# Gain of the constraint term that pulls |q| back to 1 (1/s).  It leaves exact
# solutions unchanged (it multiplies 1 - |q|^2) and removes integrator drift.
QUAT_NORM_GAIN = 1.0


@njit(nrt=True)
def quat_from_euler(phi, theta, psi):
    """Unit quaternion (body-to-NED) from roll, pitch, yaw (rad), 3-2-1 sequence."""
    cph, sph = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cth, sth = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cps, sps = math.cos(0.5 * psi), math.sin(0.5 * psi)
    q = np.empty(4)
    q[0] = cph * cth * cps + sph * sth * sps
    q[1] = sph * cth * cps - cph * sth * sps
    q[2] = cph * sth * cps + sph * cth * sps
    q[3] = cph * cth * sps - sph * sth * cps
    return q


@njit
def euler_from_quat(q0, q1, q2, q3):
    """Roll, pitch, yaw (rad) from a quaternion; pitch clipped at +-90 deg.

    Normalises first, so a slightly non-unit quaternion gives the right angles.
    """
    n = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    q0, q1, q2, q3 = q0 / n, q1 / n, q2 / n, q3 / n
    s = 2.0 * (q0 * q2 - q1 * q3)
    if s > 1.0:
        s = 1.0
    elif s < -1.0:
        s = -1.0
    theta = math.asin(s)
    phi = math.atan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2))
    psi = math.atan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3))
    return phi, theta, psi


@njit
def dcm_elements(q0, q1, q2, q3):
    """The nine elements (row by row) of the body-to-NED DCM, as scalars (no array)."""
    return (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2.0 * (q1 * q2 - q0 * q3), 2.0 * (q1 * q3 + q0 * q2),
            2.0 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2.0 * (q2 * q3 - q0 * q1),
            2.0 * (q1 * q3 - q0 * q2), 2.0 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3)


@njit(nrt=True)
def dcm_body_to_ned(q0, q1, q2, q3):
    """Direction-cosine matrix C with v_ned = C @ v_body (unit quaternion assumed)."""
    c = np.empty((3, 3))
    c[0, 0] = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
    c[0, 1] = 2.0 * (q1 * q2 - q0 * q3)
    c[0, 2] = 2.0 * (q1 * q3 + q0 * q2)
    c[1, 0] = 2.0 * (q1 * q2 + q0 * q3)
    c[1, 1] = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    c[1, 2] = 2.0 * (q2 * q3 - q0 * q1)
    c[2, 0] = 2.0 * (q1 * q3 - q0 * q2)
    c[2, 1] = 2.0 * (q2 * q3 + q0 * q1)
    c[2, 2] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    return c


@njit
def gravity_body(q0, q1, q2, q3, g):
    """Gravity acceleration (g down in NED) resolved in body axes, for a unit quaternion."""
    gx = 2.0 * (q1 * q3 - q0 * q2) * g
    gy = 2.0 * (q2 * q3 + q0 * q1) * g
    gz = (q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3) * g
    return gx, gy, gz


@njit
def rigid_body_derivatives(x, fx, fy, fz, mx, my, mz, mass, inertia, inertia_inv, g, out):
    """Write the 13 rigid-body state derivatives into ``out[0:13]``.

    ``x[0:13]`` rigid-body state; ``fx..mz`` body-axis external forces (lb) and
    moments about the c.g. (lb ft), gravity excluded; ``inertia`` the 3x3
    inertia tensor (slug ft^2; for the usual symmetric aircraft
    ``[[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]]``) and ``inertia_inv`` its
    inverse (computed once by the caller); ``g`` gravity (ft/s^2, 0 to switch
    it off).  Equations (model-notes 8.1, in vector form):

        m (dV/dt + omega x V) = F + m g_body
        I domega/dt + omega x (I omega) = M
        dq/dt = 1/2 q (x) (0, omega)  (+ norm-keeping term)
        d(pos)/dt = C_body->ned V
    """
    u, v, w, p, q, r = x[0], x[1], x[2], x[3], x[4], x[5]
    q0, q1, q2, q3 = x[6], x[7], x[8], x[9]
    n2 = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    nrm = math.sqrt(n2)
    e0, e1, e2, e3 = q0 / nrm, q1 / nrm, q2 / nrm, q3 / nrm
    gx, gy, gz = gravity_body(e0, e1, e2, e3, g)
    out[0] = fx / mass + gx - (q * w - r * v)
    out[1] = fy / mass + gy - (r * u - p * w)
    out[2] = fz / mass + gz - (p * v - q * u)
    # angular momentum h = I omega; I domega/dt = M - omega x h
    hx = inertia[0, 0] * p + inertia[0, 1] * q + inertia[0, 2] * r
    hy = inertia[1, 0] * p + inertia[1, 1] * q + inertia[1, 2] * r
    hz = inertia[2, 0] * p + inertia[2, 1] * q + inertia[2, 2] * r
    tx = mx - (q * hz - r * hy)
    ty = my - (r * hx - p * hz)
    tz = mz - (p * hy - q * hx)
    out[3] = inertia_inv[0, 0] * tx + inertia_inv[0, 1] * ty + inertia_inv[0, 2] * tz
    out[4] = inertia_inv[1, 0] * tx + inertia_inv[1, 1] * ty + inertia_inv[1, 2] * tz
    out[5] = inertia_inv[2, 0] * tx + inertia_inv[2, 1] * ty + inertia_inv[2, 2] * tz
    k = QUAT_NORM_GAIN * (1.0 - n2)
    out[6] = 0.5 * (-q1 * p - q2 * q - q3 * r) + k * q0
    out[7] = 0.5 * (q0 * p + q2 * r - q3 * q) + k * q1
    out[8] = 0.5 * (q0 * q - q1 * r + q3 * p) + k * q2
    out[9] = 0.5 * (q0 * r + q1 * q - q2 * p) + k * q3
    c = dcm_body_to_ned(e0, e1, e2, e3)
    out[10] = c[0, 0] * u + c[0, 1] * v + c[0, 2] * w
    out[11] = c[1, 0] * u + c[1, 1] * v + c[1, 2] * w
    out[12] = c[2, 0] * u + c[2, 1] * v + c[2, 2] * w


def inertia_tensor(ixx, iyy, izz, ixz=0.0, ixy=0.0, iyz=0.0):
    """3x3 inertia tensor with the usual sign convention for products of inertia."""
    return np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]], dtype=float)


class RigidBody:
    """A rigid body on its own: mass, inertia, and a force/moment function.

    ``loads(t, x)`` returns ``(fx, fy, fz, mx, my, mz)`` in body axes (gravity
    is added by the equations).  ``derivatives(t, x)`` fits the integrators of
    :mod:`helidyn.integrate.rk4`.
    """

    def __init__(self, mass, inertia, loads=None, g=32.17405):
        self.mass = float(mass)
        self.inertia = np.asarray(inertia, dtype=float)
        if self.mass <= 0 or not np.all(np.isfinite(self.inertia)) or self.inertia.shape != (3, 3):
            raise ValueError("mass must be > 0 and inertia a finite 3x3 matrix")
        if np.any(np.linalg.eigvalsh(0.5 * (self.inertia + self.inertia.T)) <= 0):
            raise ValueError("inertia tensor must be symmetric positive definite")
        self.inertia_inv = np.linalg.inv(self.inertia)
        self.loads = loads
        self.g = float(g)

    def derivatives(self, t, x, u=None):
        f = (0.0,) * 6 if self.loads is None else self.loads(t, x)
        out = np.empty(NRB)
        rigid_body_derivatives(x, f[0], f[1], f[2], f[3], f[4], f[5], self.mass, self.inertia,
                               self.inertia_inv, self.g, out)
        return out

    @staticmethod
    def state(u=0.0, v=0.0, w=0.0, p=0.0, q=0.0, r=0.0, phi=0.0, theta=0.0, psi=0.0,
              x_n=0.0, y_e=0.0, z_d=0.0):
        x = np.zeros(NRB)
        x[0:6] = (u, v, w, p, q, r)
        x[6:10] = quat_from_euler(phi, theta, psi)
        x[10:13] = (x_n, y_e, z_d)
        return x
