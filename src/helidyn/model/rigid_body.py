"""Six-degree-of-freedom flat-Earth rigid-body equations (TM-84281 App. I; equations 8.1).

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

from helidyn._jit import entry, njit
from helidyn.constants import G0
from helidyn.model.arctan import atan2

NRB = 13
# Gain of the constraint term that pulls |q| back to 1 (1/s).  It leaves exact
# solutions unchanged (it multiplies 1 - |q|^2) and removes integrator drift.
QUAT_NORM_GAIN = 1.0


def quat_from_euler(phi, theta, psi):
    """Unit quaternion (body-to-NED) from roll, pitch, yaw (rad), 3-2-1 sequence.

    Plain Python (not compiled): it builds initial states and trims, and the compiled core never
    calls it, so compiling it would only add an entry point to load (docs/internals.md).
    """
    cph, sph = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cth, sth = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cps, sps = math.cos(0.5 * psi), math.sin(0.5 * psi)
    q = np.empty(4)
    q[0] = cph * cth * cps + sph * sth * sps
    q[1] = sph * cth * cps - cph * sth * sps
    q[2] = cph * sth * cps + sph * cth * sps
    q[3] = cph * cth * sps - sph * sth * cps
    return q


@entry("UniTuple(float64, 3)(float64, float64, float64, float64)")  # the linear models call it from Python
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
    phi = atan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2))
    psi = atan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3))
    return phi, theta, psi


@njit
def dcm_elements(q0, q1, q2, q3):
    """The nine elements (row by row) of the body-to-NED DCM, as scalars (no array)."""
    return (
        q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3,
        2.0 * (q1 * q2 - q0 * q3),
        2.0 * (q1 * q3 + q0 * q2),
        2.0 * (q1 * q2 + q0 * q3),
        q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3,
        2.0 * (q2 * q3 - q0 * q1),
        2.0 * (q1 * q3 - q0 * q2),
        2.0 * (q2 * q3 + q0 * q1),
        q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3,
    )


def dcm_body_to_ned(q0, q1, q2, q3):
    """Direction-cosine matrix C with v_ned = C @ v_body (unit quaternion assumed).

    Plain Python, as :func:`quat_from_euler`; the compiled core uses :func:`dcm_elements`.
    """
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


# offsets inside the mass-properties block (helidyn.model.layout.PARAMETERS, P_MASS .. P_INV_YZ)
MB_MASS, MB_G, MB_IXX, MB_IYY, MB_IZZ, MB_IXY, MB_IXZ, MB_IYZ = 0, 1, 2, 3, 4, 5, 6, 7
MB_INV_XX, MB_INV_YY, MB_INV_ZZ, MB_INV_XY, MB_INV_XZ, MB_INV_YZ = 8, 9, 10, 11, 12, 13
NMB = 14


def mass_properties(mass, inertia, g):
    """The mass-properties block: mass (slug), g (ft/s^2), the moments and products of inertia
    I_xx, I_yy, I_zz, I_xy, I_xz, I_yz (slug ft^2; the tensor's off-diagonal elements are minus the
    products) and the six elements of the inverse tensor, in the order of the ``MB_*`` offsets.

    ``inertia`` is the symmetric 3x3 tensor (:func:`inertia_tensor`); its inverse is computed once here.
    """
    inertia = np.asarray(inertia, dtype=float)
    inv = np.linalg.inv(inertia)
    return np.array(
        [
            mass,
            g,
            inertia[0, 0],
            inertia[1, 1],
            inertia[2, 2],
            -inertia[0, 1],
            -inertia[0, 2],
            -inertia[1, 2],
            inv[0, 0],
            inv[1, 1],
            inv[2, 2],
            inv[0, 1],
            inv[0, 2],
            inv[1, 2],
        ]
    )


@njit(inline="always")
def angular_accelerations(p, q, r, mx, my, mz, mb, o):
    """Euler's equations: body angular accelerations (rad/s^2) from the moments about the c.g. (lb ft).

    ``I domega/dt = M - omega x (I omega)`` (TM-84281 App. I, rotational equations; equations 8.1),
    with the inertia tensor and its inverse from the mass-properties block ``mb[o:o + NMB]``.
    """
    ixx, iyy, izz = mb[o + MB_IXX], mb[o + MB_IYY], mb[o + MB_IZZ]
    ixy, ixz, iyz = mb[o + MB_IXY], mb[o + MB_IXZ], mb[o + MB_IYZ]
    # h = I omega, tensor [[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]] (products stored)
    hx = ixx * p - ixy * q - ixz * r
    hy = iyy * q - ixy * p - iyz * r
    hz = izz * r - ixz * p - iyz * q
    tx = mx - (q * hz - r * hy)
    ty = my - (r * hx - p * hz)
    tz = mz - (p * hy - q * hx)
    jxx, jyy, jzz = mb[o + MB_INV_XX], mb[o + MB_INV_YY], mb[o + MB_INV_ZZ]
    jxy, jxz, jyz = mb[o + MB_INV_XY], mb[o + MB_INV_XZ], mb[o + MB_INV_YZ]
    return (jxx * tx + jxy * ty + jxz * tz, jxy * tx + jyy * ty + jyz * tz, jxz * tx + jyz * ty + jzz * tz)


@njit(inline="always")
def rigid_body_derivatives(x, fx, fy, fz, mx, my, mz, mb, o, out):
    """Write the 13 rigid-body state derivatives into ``out[0:13]``.

    TM-84281 App. I, nonlinear rigid-body equations (equations 8.1), flat Earth, in vector form::

        m (dV/dt + omega x V) = F + m g_body
        I domega/dt + omega x (I omega) = M
        dq/dt = 1/2 q (x) (0, omega) + k (1 - |q|^2) q     (norm-keeping term, k = QUAT_NORM_GAIN)
        d(pos)/dt = C_body->ned V

    ``x[0:13]`` rigid-body state (u v w ft/s, p q r rad/s, quaternion, NED position ft); ``fx..mz``
    body-axis external forces (lb) and moments about the c.g. (lb ft), gravity excluded (added here
    from the attitude); ``mb[o:o + NMB]`` the mass-properties block (:func:`mass_properties`; the
    helicopter passes its parameter vector and ``P_MASS``).  This is the one implementation: the
    helicopter's derivative calls its second half :func:`rigid_body_rates` with the attitude terms
    and angular accelerations it has formed already (the same expressions, so the same bits), and
    the analytic cases of the tests check it.
    """
    q0, q1, q2, q3 = x[6], x[7], x[8], x[9]
    n2 = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    nrm = math.sqrt(n2)
    e0, e1, e2, e3 = q0 / nrm, q1 / nrm, q2 / nrm, q3 / nrm
    gx, gy, gz = gravity_body(e0, e1, e2, e3, mb[o + MB_G])
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = dcm_elements(e0, e1, e2, e3)
    pd, qd, rd = angular_accelerations(x[3], x[4], x[5], mx, my, mz, mb, o)
    rigid_body_rates(x, fx, fy, fz, pd, qd, rd, n2, gx, gy, gz, c00, c01, c02, c10, c11, c12, c20, c21, c22, mb, o, out)


@njit(inline="always")
def rigid_body_rates(
    x, fx, fy, fz, pd, qd, rd, n2, gx, gy, gz, c00, c01, c02, c10, c11, c12, c20, c21, c22, mb, o, out
):
    """The second half of :func:`rigid_body_derivatives` (TM-84281 App. I; equations 8.1): ``out[0:13]`` from
    the forces, the angular accelerations ``pd, qd, rd`` (:func:`angular_accelerations`), the squared
    quaternion norm ``n2``, gravity in body axes ``gx, gy, gz`` (:func:`gravity_body`) and the
    body-to-NED direction cosines (:func:`dcm_elements`), both of the normalised quaternion."""
    u, v, w, p, q, r = x[0], x[1], x[2], x[3], x[4], x[5]
    q0, q1, q2, q3 = x[6], x[7], x[8], x[9]
    mass = mb[o + MB_MASS]
    out[0] = fx / mass + gx - (q * w - r * v)
    out[1] = fy / mass + gy - (r * u - p * w)
    out[2] = fz / mass + gz - (p * v - q * u)
    out[3], out[4], out[5] = pd, qd, rd
    k = QUAT_NORM_GAIN * (1.0 - n2)
    out[6] = 0.5 * (-q1 * p - q2 * q - q3 * r) + k * q0
    out[7] = 0.5 * (q0 * p + q2 * r - q3 * q) + k * q1
    out[8] = 0.5 * (q0 * q - q1 * r + q3 * p) + k * q2
    out[9] = 0.5 * (q0 * r + q1 * q - q2 * p) + k * q3
    out[10] = c00 * u + c01 * v + c02 * w
    out[11] = c10 * u + c11 * v + c12 * w
    out[12] = c20 * u + c21 * v + c22 * w


def inertia_tensor(ixx, iyy, izz, ixz=0.0, ixy=0.0, iyz=0.0):
    """3x3 inertia tensor with the usual sign convention for products of inertia."""
    return np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]], dtype=float)


class RigidBody:
    """A rigid body on its own: mass, inertia, and a force/moment function.

    ``loads(t, x)`` returns ``(fx, fy, fz, mx, my, mz)`` in body axes (gravity
    is added by the equations).  ``derivatives(t, x)`` fits the integrators of
    :mod:`helidyn.integrate.rk4`.
    """

    def __init__(self, mass, inertia, loads=None, g=G0):
        self.mass = float(mass)
        self.inertia = np.asarray(inertia, dtype=float)
        if self.mass <= 0 or not np.all(np.isfinite(self.inertia)) or self.inertia.shape != (3, 3):
            raise ValueError("mass must be > 0 and inertia a finite 3x3 matrix")
        if np.any(np.linalg.eigvalsh(0.5 * (self.inertia + self.inertia.T)) <= 0):
            raise ValueError("inertia tensor must be symmetric positive definite")
        self.inertia_inv = np.linalg.inv(self.inertia)
        self.loads = loads
        self.g = float(g)
        self.mass_block = mass_properties(self.mass, self.inertia, self.g)

    def derivatives(self, t, x, u=None):
        f = (0.0,) * 6 if self.loads is None else self.loads(t, x)
        out = np.empty(NRB)
        rigid_body_derivatives(
            np.asarray(x, dtype=float),
            float(f[0]),
            float(f[1]),
            float(f[2]),
            float(f[3]),
            float(f[4]),
            float(f[5]),
            self.mass_block,
            0,
            out,
        )
        return out

    @staticmethod
    def state(u=0.0, v=0.0, w=0.0, p=0.0, q=0.0, r=0.0, phi=0.0, theta=0.0, psi=0.0, x_n=0.0, y_e=0.0, z_d=0.0):
        x = np.zeros(NRB)
        x[0:6] = (u, v, w, p, q, r)
        x[6:10] = quat_from_euler(phi, theta, psi)
        x[10:13] = (x_n, y_e, z_d)
        return x
