"""Rotor-speed degree of freedom, engine and rpm governor (Appendix G).

    J dOmega/dt = Q_E - Q_R,   Q_R = Q_MR + (Omega_TR/Omega) Q_TR
    Q_E = 550 P_E / Omega                      (power to torque at the current speed)
    tau_E dP_g/dt = -(P_g - P_E0) + K_E dW_f   (first-order engine lag on fuel flow)
    dW_f = -(G1 dOmega + G2 int(dOmega) + G3 dOmega_dot)   (PID governor, lb/hr)
    tau_T dx_T/dt = s_T - x_T,  P_E = clip(x_T P_g, 0, P_max)   (throttle on/off)

The governor integrator is frozen while the throttle switch is off (docs
deviation D8), and while the delivered power sits at a limit of its clip with
the rotor-speed error driving it further into that limit (conditional
integration, the usual anti-windup; docs deviation D23): at full power with
the rotor slow, or at zero power with the rotor fast, the integral no longer
grows, so the governor recovers at once when the demand comes back within
the engine's range (docs/equations 6.1; the realization of the throttle is
ours, docs deviation D8).
"""

from __future__ import annotations

from helidyn._jit import njit
from helidyn.constants import FTLBS_PER_HP


@njit
def engine_power(p_gas, x_throttle, p_max):
    """Shaft power delivered, hp: throttle state times gas-generator power, clipped to [0, P_max]."""
    pe = x_throttle * p_gas
    if pe < 0.0:
        pe = 0.0
    elif pe > p_max:
        pe = p_max
    return pe


@njit
def engine_derivatives(
    omega,
    omega0,
    p_gas,
    x_throttle,
    gov_int,
    q_required,
    throttle_switch,
    polar_inertia,
    gain,
    tau_e,
    tau_t,
    g1,
    g2,
    g3,
    p_e0,
    p_max,
):
    """(dOmega/dt, dP_g/dt, dx_T/dt, d(gov_int)/dt) for the governed rotor-speed DOF."""
    pe = engine_power(p_gas, x_throttle, p_max)
    q_e = FTLBS_PER_HP * pe / omega
    omega_dot = (q_e - q_required) / polar_inertia
    d_omega = omega - omega0
    dwf = -(g1 * d_omega + g2 * gov_int + g3 * omega_dot)
    p_dot = (-(p_gas - p_e0) + gain * dwf) / tau_e
    xt_dot = (throttle_switch - x_throttle) / tau_t
    int_dot = d_omega if throttle_switch > 0.5 else 0.0
    # anti-windup (D23): no integration into a saturated power limit
    pe_raw = x_throttle * p_gas
    if (pe_raw >= p_max and d_omega < 0.0) or (pe_raw <= 0.0 and d_omega > 0.0):
        int_dot = 0.0
    return omega_dot, p_dot, xt_dot, int_dot
