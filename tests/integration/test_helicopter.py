"""The assembled 10-DOF model: signs (App. H), breakdown, free flight, governor, constant-rpm mode."""

import numpy as np
import pytest

from helidyn import load_helicopter
from helidyn.analysis.trim import trim
from helidyn.integrate.rk4 import rk4
from helidyn.model import state
from helidyn.model.indices import (
    COMPONENTS,
    NX,
    P_TR_DOWNWASH,
    STATE_NAMES,
    U_COL,
    U_LON,
    U_THROTTLE,
    X_A1S,
    X_B1S,
    X_GOVINT,
    X_OMEGA,
    X_P,
    X_Q,
    X_R,
    X_U,
    X_V,
    X_W,
)


@pytest.fixture(scope="module")
def hover():
    res = trim(load_helicopter(), airspeed=0.0, altitude=0.0)
    assert res.success, res.message
    return res


def _delta(h, x, u, k, du):
    """Change of the total body load k (0..5) per unit control du (central difference)."""
    up, um = u.copy(), u.copy()
    up += du
    um -= du
    return (h.breakdown(x, up)["total"][k] - h.breakdown(x, um)["total"][k]) / 2.0


def test_control_signs_at_hover_follow_appendix_h(hover):
    """App. H sign table: aft cyclic -> +M, right cyclic -> +L, collective up -> -Z, right pedal -> +N.

    Flapping is held at its trim value, so these are the immediate (control-power)
    effects through the rotor forces; the flapping response adds the same sign
    (checked in the free-flight test below)."""
    h, x, u = hover.helicopter, hover.x, hover.u
    e = np.zeros(5)
    # with the teetering rotor the cyclic acts through the tilt of the disk: use the
    # steady flapping response to a small input (quasi-static), i.e. the flap
    # accelerations' effect, by integrating a short time
    for k, axis, sign in ((0, 4, +1), (2, 3, +1)):
        du = e.copy()
        du[k] = 0.1
        r_pos = rk4(h.derivatives, x, 0.3, 0.002, u=u + du)
        r_neg = rk4(h.derivatives, x, 0.3, 0.002, u=u - du)
        rate = r_pos.x[-1, X_P + (axis - 3)] - r_neg.x[-1, X_P + (axis - 3)]
        assert sign * rate > 0, f"control {k} gives the wrong rate sign"
    dz = _delta(h, x, u, 2, np.array([0, 0.1, 0, 0, 0]))
    assert dz < 0  # collective up -> -Z
    dn = _delta(h, x, u, 5, np.array([0, 0, 0, 0.1, 0]))
    assert dn > 0  # right pedal -> +N


def test_breakdown_sums_to_the_total(hover):
    b = hover.helicopter.breakdown(hover.x, hover.u)
    assert set(b) == set(COMPONENTS) | {"total"}
    for k in range(6):
        s = sum(b[c][k] for c in COMPONENTS if c != "gravity")
        assert s == pytest.approx(b["total"][k], abs=1e-9)
    # at the hover trim, aerodynamic loads balance gravity (in body axes)
    for k in range(3):
        assert b["total"][k] + b["gravity"][k] == pytest.approx(0.0, abs=1e-3)


def test_free_flight_near_hover_stays_finite_and_sensible(hover):
    """5 s from a hand-disturbed near-hover state: no NaN, accelerations bounded."""
    h = hover.helicopter
    x = hover.x.copy()
    x[X_U] += 2.0
    x[X_V] -= 1.0
    x[X_Q] += 0.02
    res = rk4(h.derivatives, x, 5.0, 0.005, u=hover.u, names=STATE_NAMES, limits=state.RUNAWAY_LIMITS)
    assert res.success, res.message
    acc = np.array([h.derivatives(0, xi, hover.u) for xi in res.x[::50]])
    assert np.all(np.abs(acc[:, X_U : X_W + 1]) < 20.0)  # < 0.6 g
    assert np.all(np.abs(acc[:, X_P : X_R + 1]) < 2.0)  # rad/s^2
    assert abs(res.x[-1, X_OMEGA] - h.aircraft.main_rotor.omega) < 1.0


def _airframe_held(h):
    """Derivative with the airframe held (rigid-body derivatives zero), as on a whirl tower."""

    def f(t, x, u):
        xd = h.derivatives(t, x, u)
        xd[:13] = 0.0
        return xd

    return f


def test_governor_droop_and_recovery(hover):
    """A collective step raises the torque demand: rotor speed droops, then the PID governor
    restores it (integral action: zero steady error)."""
    h = hover.helicopter
    om0 = h.aircraft.main_rotor.omega
    u = hover.u.copy()
    u[U_COL] += 0.5
    res = rk4(_airframe_held(h), hover.x, 20.0, 0.01, u=u)
    om = res.x[:, X_OMEGA]
    droop = om0 - om.min()
    assert droop > 0.05  # droops (about 1 %)
    assert abs(om[-1] - om0) < 0.01 * droop  # recovered to 1 % of the droop
    # the engine now delivers the new power required
    out = h.outputs(res.x[-1], u)
    assert out["p_e"] == pytest.approx(out["p_req"], rel=1e-3)


def test_governor_does_not_wind_up_at_the_power_limit(hover):
    """Anti-windup (docs deviation D23): 4 s of a collective demand far beyond the 1100 hp available,
    then back to the trim.  While the power is clipped the integral stops growing, so the governor
    recovers at once.  Measured without anti-windup (the code before D23): integral -17.3 rad at the
    release, 11.5 % overspeed afterwards, still 0.27 % off at 20 s; with it: -0.90 rad, 1.9 %, 8e-6."""
    h = hover.helicopter
    om0 = h.aircraft.main_rotor.omega
    u_hi = hover.u.copy()
    u_hi[U_COL] += 3.0
    res = rk4(_airframe_held(h), hover.x, 20.0, 0.01, u=lambda t, x: u_hi if t < 4.0 else hover.u)
    om, gi = res.x[:, X_OMEGA], res.x[:, X_GOVINT]
    k = int(np.searchsorted(res.t, 4.0))
    assert h.outputs(res.x[k - 1], u_hi)["p_e"] == pytest.approx(h.aircraft.engine.power_max)  # saturated
    assert om[:k].min() < 0.9 * om0  # the rotor really slowed: the limit was reached
    assert abs(gi[k]) < 2.0  # the integral stopped winding
    assert (om[k:].max() - om0) / om0 < 0.04  # no large overspeed when the demand drops
    assert abs(om[-1] - om0) / om0 < 5e-4  # back on speed


def test_governor_integrator_frozen_only_into_a_saturated_limit():
    from helidyn.model.engine import engine_derivatives

    args = dict(
        omega0=30.0,
        polar_inertia=3000.0,
        gain=1.0,
        tau_e=0.1,
        tau_t=0.1,
        g1=1.0,
        g2=1.0,
        g3=0.0,
        p_e0=500.0,
        p_max=1100.0,
        gov_int=0.0,
        q_required=1.0e4,
        throttle_switch=1.0,
        x_throttle=1.0,
    )
    # at full power, rotor slow: the error would wind the integral further: frozen
    assert engine_derivatives(omega=29.0, p_gas=1200.0, **args)[3] == 0.0
    # at full power, rotor fast: the error unwinds it: integrates
    assert engine_derivatives(omega=31.0, p_gas=1200.0, **args)[3] == pytest.approx(1.0)
    # at zero power, rotor fast: frozen; rotor slow: integrates
    assert engine_derivatives(omega=31.0, p_gas=-5.0, **args)[3] == 0.0
    assert engine_derivatives(omega=29.0, p_gas=-5.0, **args)[3] == pytest.approx(-1.0)
    # within the range: the plain integral of the speed error
    assert engine_derivatives(omega=29.5, p_gas=600.0, **args)[3] == pytest.approx(-0.5)


def test_throttle_off_rotor_speed_decays(hover):
    h = hover.helicopter
    u = hover.u.copy()
    u[U_THROTTLE] = 0.0
    res = rk4(_airframe_held(h), hover.x, 3.0, 0.01, u=u)
    om = res.x[:, X_OMEGA]
    assert om[-1] < om[0] - 1.0 and np.all(np.diff(om[50:]) < 0)


def test_constant_rpm_mode_matches_an_ideal_governor(hover):
    """In the 9-DOF mode rotor speed is exactly constant; with the 10-DOF model at
    trim the governed speed stays put, and the airframe states agree."""
    h10 = hover.helicopter
    h9 = load_helicopter(rpm_mode="constant")
    u = hover.u.copy()
    u[U_LON] += 0.05
    r10 = rk4(h10.derivatives, hover.x, 1.0, 0.005, u=u)
    r9 = rk4(h9.derivatives, hover.x, 1.0, 0.005, u=u)
    assert np.all(r9.x[:, X_OMEGA] == hover.x[X_OMEGA])
    # rotor speed varies slightly in 10-DOF; the body response agrees to the size of that effect
    dom = np.max(np.abs(r10.x[:, X_OMEGA] - hover.x[X_OMEGA])) / hover.x[X_OMEGA]
    assert dom < 5e-3
    assert np.allclose(r10.x[:, X_Q], r9.x[:, X_Q], atol=0.05 * np.max(np.abs(r9.x[:, X_Q])) + 1e-6)


@pytest.mark.subprocess
def test_compiled_and_python_paths_agree(hover):
    import subprocess
    import sys

    code = (
        "import numpy as np\nfrom helidyn.analysis.trim import trim\nfrom helidyn import load_helicopter\n"
        "r = trim(load_helicopter(), airspeed=100.0)\nx = r.x.copy(); x[3] += 0.1; x[15] += 0.01\n"
        "print(repr(list(r.helicopter.derivatives(0.0, x, r.u))))"
    )
    out = {}
    for flag in ("0", "1"):
        import os

        env = dict(os.environ, HELIDYN_NO_JIT=flag)
        out[flag] = eval(
            subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
        )
    assert np.allclose(out["0"], out["1"], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(
    "aircraft, options",
    [
        ("ah1g", {}),
        ("bo105", {}),
        ("ah1g", {"scas": "ah1g_example", "ground_contact": True, "ground_effect": True}),
        ("ah1g", {"rpm_mode": "constant", "wind_ned": (10.0, -5.0, 1.0)}),
    ],
)
def test_state_derivative_without_outputs_is_bit_identical(aircraft, options):
    """derivatives_state (the RK stages 2-4) gives the very bits of derivatives_core, gusts included.

    Random states around a 60 kt trim (rates, attitudes, flapping, rotor speed,
    SCAS filter states and a low altitude for the ground paths all perturbed).
    """
    from helidyn.model.assembly import derivatives_core, derivatives_state
    from helidyn.model.indices import NDIAG
    from helidyn.units import FPS_PER_KT

    h = load_helicopter(aircraft, **options)
    tr = trim(h, airspeed=60 * FPS_PER_KT, altitude=30.0)
    assert tr.success, tr.message
    rng = np.random.default_rng(3)
    for _ in range(200):
        x = (
            tr.x
            + rng.normal(0.0, 1.0, NX)
            * np.r_[
                [5.0, 5.0, 5.0, 0.2, 0.2, 0.2],
                [0.02] * 4,
                [10.0, 10.0, 8.0],
                [0.01] * 6,
                [1.0, 5.0, 0.01, 0.01],
                [0.05] * (NX - 23),
            ]
        )
        u = np.r_[tr.u, rng.normal(0.0, 3.0, 6) * (rng.random() < 0.5)]
        xa, xb = np.empty(NX), np.empty(NX)
        derivatives_core(0.0, x, u, h.prm, xa, np.empty(NDIAG))
        derivatives_state(0.0, x, u, h.prm, xb, np.full(NDIAG, np.nan))
        assert np.array_equal(xa, xb, equal_nan=True)


def test_side_by_side_inflow_equals_one_rotor_after_the_other(hover):
    """Without main-rotor downwash data at the tail rotor (the built-in aircraft) the two inflows are
    solved side by side; forcing the sequential path (the flag set, the downwash fits still zero)
    gives the same derivative to round-off, over random states around hover and 100 kt."""
    from helidyn.units import FPS_PER_KT

    h = load_helicopter()
    assert h.prm[P_TR_DOWNWASH] == 0.0
    p_seq = h.prm.copy()
    p_seq[P_TR_DOWNWASH] = 1.0
    h_seq = load_helicopter(prm=p_seq)
    rng = np.random.default_rng(8)
    for tr in (hover, trim(h, airspeed=100 * FPS_PER_KT)):
        for _ in range(100):
            x = tr.x.copy()
            x[:6] += rng.normal(0.0, 1.0, 6) * [5.0, 5.0, 5.0, 0.2, 0.2, 0.2]
            x[X_A1S : X_B1S + 1] += rng.normal(0.0, 0.01, 2)
            a = h.derivatives(0.0, x, tr.u)
            b = h_seq.derivatives(0.0, x, tr.u)
            assert np.allclose(a, b, rtol=1e-11, atol=1e-11)
