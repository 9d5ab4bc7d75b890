"""Turbulence and wind wired into the model: local air velocity at every component, runs, linear E."""

import functools

import numpy as np
import pytest

from helidyn import load_helicopter
from helidyn.analysis.linearize import linearize_full
from helidyn.analysis.trim import trim
from helidyn.environment.turbulence import DrydenTurbulence
from helidyn.environment.wind import mean_wind_ned
from helidyn.integrate.envelope import Envelope
from helidyn.model.indices import COMPONENTS, GUST_NAMES, NU, NU_GUST, U_GUST, X_Q, X_Q0, X_U, X_W
from helidyn.sim.events import turbulence_switch
from helidyn.sim.run import simulate as _simulate
from helidyn.units import FPS_PER_KT

# These runs start from the sea-level trims of the paper: they fly far from any ground (the
# flight envelope with its ground is tested in test_envelope.py).
simulate = functools.partial(_simulate, envelope=Envelope(ground=False))

KT = FPS_PER_KT


@pytest.fixture(scope="module")
def tr80():
    return trim(load_helicopter(), airspeed=80 * KT)


def _gust_u(tr, g):
    u = np.zeros(NU_GUST)
    u[:NU] = tr.u
    u[U_GUST:] = g
    return u


def test_velocity_gust_equals_the_opposite_aircraft_velocity_at_every_component(tr80):
    """An air-mass velocity (u_g, v_g, w_g) is the same to every component as the aircraft moving
    the other way: compare the per-component breakdown (rotor hub, tail rotor, HS, VF, fuselage)."""
    h = tr80.helicopter
    g = np.array([3.0, -2.0, 4.0, 0.0, 0.0, 0.0])
    x = tr80.x.copy()
    x[X_U : X_W + 1] -= g[:3]
    a = h.breakdown(tr80.x, _gust_u(tr80, g))
    b = h.breakdown(x, tr80.u)
    for comp in COMPONENTS[:-1]:
        assert np.allclose(a[comp], b[comp], rtol=1e-12, atol=1e-9), comp
    assert any(abs(a[c][2] - h.breakdown(tr80.x, tr80.u)[c][2]) > 1.0 for c in COMPONENTS[:-1])


def test_rate_gust_enters_the_local_velocities_but_not_the_inertial_terms(tr80):
    """A pitch-rate gust q_g changes the air velocity along the airframe like a body pitch rate -q_g
    (the tail at x = -l sees w_air - q_g l): the stabilizer load equals the one of a pitch rate of -q_g,
    while the rigid-body kinematics keep the body rates."""
    h = tr80.helicopter
    qg = 0.05
    a = h.breakdown(tr80.x, _gust_u(tr80, [0, 0, 0, 0, qg, 0]))
    x = tr80.x.copy()
    x[X_Q] -= qg
    b = h.breakdown(x, tr80.u)
    # (to 1e-4: the main rotor keeps the body rate in its flapping equation, so its inflow -- and the
    # downwash these components sit in -- differs by the rotor's small q-sensitivity)
    for comp in ("horizontal_stabilizer", "vertical_fin", "fuselage", "tail_rotor"):
        assert np.allclose(a[comp], b[comp], rtol=1e-4, atol=1e-6), comp
    assert abs(a["horizontal_stabilizer"][2] - h.breakdown(tr80.x, tr80.u)["horizontal_stabilizer"][2]) > 1.0
    xd_gust = h.derivatives(0.0, tr80.x, _gust_u(tr80, [0, 0, 0, 0, qg, 0]))
    assert xd_gust[X_Q0] == h.derivatives(0.0, tr80.x, tr80.u)[X_Q0]  # kinematics use body rates


def test_zero_intensity_has_no_effect_at_all(tr80):
    calm = DrydenTurbulence(0.01, seed=3, sigmas=(0.0, 0.0, 0.0), scale_lengths=(500.0, 500.0, 500.0), b_ft=44.0)
    a = simulate(tr80, 2.0, dt=0.01, turbulence=calm)
    b = simulate(tr80, 2.0, dt=0.01)
    assert np.array_equal(a.states(), b.states())


def test_same_seed_same_run_and_on_off_at_run_time(tr80):
    def turb(seed):
        return DrydenTurbulence.for_aircraft(
            tr80.helicopter.aircraft, 0.01, seed=seed, severity="moderate", h_agl_ft=500.0
        )

    a = simulate(tr80, 3.0, dt=0.01, turbulence=turb(7))
    b = simulate(tr80, 3.0, dt=0.01, turbulence=turb(7))
    c = simulate(tr80, 3.0, dt=0.01, turbulence=turb(8))
    assert np.array_equal(a.states(), b.states()) and not np.allclose(a.states(), c.states())
    assert np.std(a["w_g"]) > 0.5
    d = simulate(tr80, 3.0, dt=0.01, turbulence=turb(7), events=[turbulence_switch(1.0, False)])
    k = 100
    assert np.array_equal(a.states()[: k + 1], d.states()[: k + 1])
    assert np.all(d["w_g"][k + 1 :] == 0.0)
    with pytest.raises(ValueError, match="dt"):
        simulate(tr80, 1.0, dt=0.02, turbulence=turb(7))


def test_log_profile_wind_enters_the_air_relative_velocity(tr80):
    wind = lambda h: mean_wind_ned(h, 20.0, 180.0, log_profile=True)  # from the south: tailwind
    h = simulate(tr80, 0.5, dt=0.01, wind=wind, ground_elevation=-200.0)  # 200 ft above ground
    w = mean_wind_ned(200.0, 20.0, 180.0, log_profile=True)
    assert w[0] > 0  # blowing north
    assert h["airspeed_kt"][0] == pytest.approx((80 * KT - w[0]) / KT, rel=1e-6)


def test_disturbance_input_matrix(tr80):
    lm = linearize_full(tr80, gusts=True)
    assert lm.E.shape == (len(lm.states), 6) and lm.disturbances == GUST_NAMES
    # a velocity gust acts exactly like minus the velocity columns on the aerodynamic rows
    for j, name in enumerate(("u", "v", "w")):
        col = lm.A[:, lm.index(name)].copy()
        # remove the kinematic (non-aerodynamic) parts: body velocities appear in omega x V only through
        # rates, which are zero at this straight-flight trim, and in no kinematic row
        assert np.allclose(lm.E[:, j], -col, atol=1e-6 * np.max(np.abs(col)) + 1e-9)
