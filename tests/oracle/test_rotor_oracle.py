"""The closed-form rotor (App. C/D) against the independent blade-element oracle.

The oracle (helidyn/verification/blade_element.py) was written from the paper's
stated assumptions alone (rigid blades, strip theory, small angles, uniform
inflow, no reverse flow, no stall, tip loss 1), integrating numerically over
radius and azimuth and summing blades; it never saw the closed forms.

Tolerances, and why:
* eps = 0 (the AH-1G teetering rotor and every tail rotor): the closed forms
  are the exact first-harmonic averages of the same strip theory, so only
  round-off and quadrature error remain: 1e-9 of each output's scale.
* eps = 0.05 (articulated): the closed forms keep terms to O(eps^2); the
  dropped O(eps^3) terms are ~1e-4 of the scale (eps^3 = 1.25e-4): 2e-3.
The 2/rev (n_b-per-rev) harmonics are dropped in both by construction
(the oracle averages over the revolution).
"""

import math

import numpy as np
import pytest

from helidyn.model import rotor
from helidyn.model.indices import RP_SIGMA
from helidyn.verification.blade_element import RotorCase, flap_accelerations, loads

RNG = np.random.default_rng(20261212)
MAX_ERR = {}  # (output, mu, eps) -> largest relative discrepancy, printed by the summary test


def _rp(case):
    sigma = case.n_b * case.c / (math.pi * case.R)
    return rotor.rotor_parameters(
        case.R,
        case.a,
        sigma,
        case.n_b,
        case.c,
        case.eps,
        case.I_beta,
        case.M_beta,
        case.K_beta,
        case.K1,
        case.theta_t,
        0.0,
        False,
        blade_mass=0.0,
        g=case.g,
    )


def closed_form(case):
    """The helidyn closed forms evaluated at an oracle case (hub-wind inputs)."""
    rp = _rp(case)
    om = case.Omega
    gam = rotor.lock_number(rp, case.rho)
    pb, qb = case.p_w / om, case.q_w / om
    a0p, a1p, b1p = case.a0d / om, case.a1d / om, case.b1d / om
    dd = rotor.flap_accelerations(
        rp,
        gam,
        om,
        case.mu,
        case.lam,
        pb,
        qb,
        case.pdot_w,
        case.qdot_w,
        case.theta0,
        case.A1c,
        case.B1c,
        case.n_H,
        case.a0,
        case.a1,
        case.b1,
        case.a0d,
        case.a1d,
        case.b1d,
    )
    f0 = case.rho * math.pi * case.R**2 * (om * case.R) ** 2 * rp[RP_SIGMA] * case.a / 2
    tc = rotor.thrust_coefficient_over_f0(
        rp, case.mu, case.lam, pb, case.theta0, case.B1c, case.a0, case.a1, case.b1, a0p, b1p
    )
    T = f0 * tc - case.n_b * case.M_beta / case.g * case.a0dd
    h, y, q = rotor.hub_wind_forces(
        rp,
        case.mu,
        case.lam,
        pb,
        qb,
        case.theta0,
        case.A1c,
        case.B1c,
        case.delta,
        case.a0,
        case.a1,
        case.b1,
        a0p,
        a1p,
        b1p,
    )
    lw, mw = rotor.hub_wind_moments(
        rp,
        case.rho,
        om,
        case.mu,
        case.lam,
        pb,
        qb,
        case.theta0,
        case.A1c,
        case.B1c,
        case.a0,
        case.a1,
        case.b1,
        a0p,
        a1p,
        b1p,
        case.a1d,
        case.b1d,
        case.a1dd,
        case.b1dd,
        case.p_w,
        case.q_w,
    )
    return {
        "T": T,
        "H": f0 * h,
        "Y": f0 * y,
        "Q": f0 * case.R * q,
        "L_w": lw,
        "M_w": mw,
        "a0dd": dd[0],
        "a1dd": dd[1],
        "b1dd": dd[2],
    }


def oracle(case):
    out = loads(case)
    a0dd, a1dd, b1dd = flap_accelerations(case)
    return {
        "T": out["T"],
        "H": out["H"],
        "Y": out["Y"],
        "Q": out["Q"],
        "L_w": out["L_w"],
        "M_w": out["M_w"],
        "a0dd": a0dd,
        "a1dd": a1dd,
        "b1dd": b1dd,
    }


def random_case(mu, eps):
    """A manoeuvring state: every input of the model nonzero."""
    u = RNG.uniform
    kw = dict(
        mu=mu,
        eps=eps,
        K_beta=0.0 if eps == 0 else 3.0e4,
        K1=u(-0.3, 0.3),
        lam=u(-0.08, 0.02),
        p_w=u(-0.5, 0.5),
        q_w=u(-0.5, 0.5),
        pdot_w=u(-1, 1),
        qdot_w=u(-1, 1),
        theta0=u(0.1, 0.35),
        A1c=u(-0.05, 0.05),
        B1c=u(-0.1, 0.1),
        n_H=u(0.7, 1.5),
        a0=u(0.0, 0.08),
        a1=u(-0.05, 0.05),
        b1=u(-0.05, 0.05),
        a0d=u(-0.3, 0.3),
        a1d=u(-0.5, 0.5),
        b1d=u(-0.5, 0.5),
        a0dd=u(-5, 5),
        a1dd=u(-5, 5),
        b1dd=u(-5, 5),
        delta=u(0.009, 0.012),
    )
    return RotorCase(**kw)


SCALE_CASES = 12


def _scales(eps):
    """Typical size (RMS over random states) of each output, to normalise errors."""
    vals = [oracle(random_case(mu, eps)) for mu in (0.0, 0.15, 0.3) for _ in range(4)]
    return {k: math.sqrt(np.mean([v[k] ** 2 for v in vals])) for k in vals[0]}


SCALES = {0.0: _scales(0.0), 0.05: _scales(0.05)}
TOL = {0.0: 1e-9, 0.05: 2e-3}


@pytest.mark.parametrize("eps", [0.0, 0.05])
@pytest.mark.parametrize("mu", [0.0, 0.1, 0.2, 0.3])
def test_outputs_match_the_oracle(mu, eps):
    for _ in range(5):
        case = random_case(mu, eps)
        a, b = closed_form(case), oracle(case)
        for k in a:
            if eps == 0.0 and k in ("L_w", "M_w"):
                assert a[k] == 0.0 and abs(b[k]) < 1e-9 * SCALES[eps]["T"] * case.R
                continue
            err = abs(a[k] - b[k]) / SCALES[eps][k]
            MAX_ERR[(k, mu, eps)] = max(MAX_ERR.get((k, mu, eps), 0.0), err)
            assert err < TOL[eps], (k, a[k], b[k], err)


INPUTS = (
    "theta0",
    "theta_t",
    "A1c",
    "B1c",
    "lam",
    "p_w",
    "q_w",
    "pdot_w",
    "qdot_w",
    "a0",
    "a1",
    "b1",
    "a0d",
    "a1d",
    "b1d",
    "a0dd",
    "a1dd",
    "b1dd",
    "n_H",
)
STEPS = {
    "a0dd": 1.0,
    "a1dd": 1.0,
    "b1dd": 1.0,
    "pdot_w": 0.1,
    "qdot_w": 0.1,
    "n_H": 0.1,
    "p_w": 0.01,
    "q_w": 0.01,
    "a0d": 0.01,
    "a1d": 0.01,
    "b1d": 0.01,
}


@pytest.mark.parametrize("eps", [0.0, 0.05])
@pytest.mark.parametrize("mu", [0.1, 0.3])
def test_every_sensitivity_matches_the_oracle(mu, eps):
    """d(output)/d(input) by central differences of both models, for every input."""
    case = random_case(mu, eps)
    for name in INPUTS:
        h = STEPS.get(name, 1e-3)
        cp = case.replace(**{name: getattr(case, name) + h})
        cm = case.replace(**{name: getattr(case, name) - h})
        da = {k: (closed_form(cp)[k] - closed_form(cm)[k]) / (2 * h) for k in SCALES[eps]}
        db = {k: (oracle(cp)[k] - oracle(cm)[k]) / (2 * h) for k in SCALES[eps]}
        for k in da:
            scale = SCALES[eps][k] / (abs(getattr(case, name)) + h * 10 + 0.05)
            assert abs(da[k] - db[k]) <= max(TOL[eps], 1e-7) * max(scale, abs(db[k])), (name, k, da[k], db[k])


def test_tail_rotor_quasi_static_limit_matches_the_oracle():
    """App. D: no cyclic, eps = 0, coning preset, flapping from the quasi-static balance."""
    from helidyn.verification.blade_element import steady_flapping

    case = RotorCase(
        R=4.25,
        c=0.701,
        Omega=168.44,
        I_beta=1.528,
        M_beta=0.0,
        K1=0.5773,
        theta_t=0.0,
        mu=0.2,
        lam=-0.02,
        p_w=0.2,
        q_w=-0.3,
        theta0=0.15,
        a0=0.02618,
    )
    a0, a1, b1 = steady_flapping(case, fix_a0=True)
    rp = _rp(case)
    gam = rotor.lock_number(rp, case.rho)
    a1c, b1c = rotor.tail_rotor_flapping(
        gam, case.K1, case.mu, case.a0, case.theta0, 0.0, case.lam, case.p_w / case.Omega, case.q_w / case.Omega
    )
    assert a1c == pytest.approx(a1, abs=1e-9) and b1c == pytest.approx(b1, abs=1e-9)


def test_report_largest_discrepancies():
    """Not a check of its own: prints the table the closing note quotes (run with -s)."""
    if not MAX_ERR:
        pytest.skip("run together with test_outputs_match_the_oracle")
    for eps in (0.0, 0.05):
        for mu in (0.1, 0.2, 0.3):
            row = {k: v for (k, m, e), v in MAX_ERR.items() if m == mu and e == eps}
            print(f"eps={eps} mu={mu}: " + ", ".join(f"{k} {v:.1e}" for k, v in sorted(row.items())))


@pytest.mark.parametrize("mu,tol", [(0.0, 1e-9), (0.15, 5e-4), (0.3, 1.5e-3)])
def test_single_blade_rotating_frame_simulation_matches_tip_path_plane_steady_solution(mu, tol):
    """One blade's flap equation integrated in the rotating frame until periodic: its steady first
    harmonics equal the tip-path-plane steady solution of the closed forms.  At mu = 0 the motion is
    pure first harmonic (tolerance: integration error); at mu > 0 the blade also flaps at 2/rev and
    above, which the first-harmonic model leaves out; the oracle measured that truncation as
    (0.5-0.9) mu times the 2/rev amplitude, about 1e-4 rad at mu = 0.15 and 1e-3 rad at 0.3."""
    from helidyn.verification.blade_element import single_blade_time_history

    case = RotorCase(mu=mu, lam=-0.02, theta0=0.2, B1c=0.03, A1c=-0.01, p_w=0.05, q_w=-0.04)
    rp = _rp(case)
    gam = rotor.lock_number(rp, case.rho)
    om = case.Omega

    def resid(z):
        return np.array(
            rotor.flap_accelerations(
                rp,
                gam,
                om,
                mu,
                case.lam,
                case.p_w / om,
                case.q_w / om,
                0.0,
                0.0,
                case.theta0,
                case.A1c,
                case.B1c,
                1.0,
                z[0],
                z[1],
                z[2],
                0.0,
                0.0,
                0.0,
            )
        )

    z = np.array([0.05, 0.0, 0.0])
    for _ in range(5):  # the steady equations are linear: one Newton step is exact
        J = np.column_stack([(resid(z + dz) - resid(z - dz)) / 2e-6 for dz in np.eye(3) * 1e-6])
        z = z - np.linalg.solve(J, resid(z))
    sim = single_blade_time_history(case)
    assert np.allclose(sim, z, atol=tol), (sim, z)
