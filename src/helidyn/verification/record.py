"""The validation record: the verification evidence in human form (``helidyn validate``).

Each check compares helidyn with something independent of the code under
test and reports what was measured, the tolerance and why, and whether it
passed.  The same comparisons are tests in ``tests/``; this module recomputes
the headline numbers so a user can regenerate the record for their own
version and configuration.  External references: the paper (TM-84281) gives
no AH-1G trim, derivative or eigenvalue data in the text available here, and
no primary AH-1G flight data are in reach; the record says so rather than
invent a comparison.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from helidyn.model.indices import X_Q


@dataclass
class Check:
    area: str
    name: str
    reference: str
    measured: str
    tolerance: str
    passed: bool
    seconds: float = 0.0


def _rotor_oracle(quick):
    from helidyn.model import rotor
    from helidyn.verification.blade_element import RotorCase, flap_accelerations, loads

    rng = np.random.default_rng(1)
    out = []
    for eps, tol in ((0.0, 1e-9), (0.05, 2e-3)):
        worst = {}
        scales = {}
        cases = []
        for mu in (0.1, 0.2, 0.3):
            for _ in range(2 if quick else 5):
                kw = dict(
                    mu=mu,
                    eps=eps,
                    K_beta=0.0 if eps == 0 else 3e4,
                    K1=rng.uniform(-0.3, 0.3),
                    lam=rng.uniform(-0.08, 0.02),
                    p_w=rng.uniform(-0.5, 0.5),
                    q_w=rng.uniform(-0.5, 0.5),
                    pdot_w=rng.uniform(-1, 1),
                    qdot_w=rng.uniform(-1, 1),
                    theta0=rng.uniform(0.1, 0.35),
                    A1c=rng.uniform(-0.05, 0.05),
                    B1c=rng.uniform(-0.1, 0.1),
                    a0=rng.uniform(0, 0.08),
                    a1=rng.uniform(-0.05, 0.05),
                    b1=rng.uniform(-0.05, 0.05),
                    a0d=rng.uniform(-0.3, 0.3),
                    a1d=rng.uniform(-0.5, 0.5),
                    b1d=rng.uniform(-0.5, 0.5),
                    a0dd=rng.uniform(-5, 5),
                )
                cases.append((mu, RotorCase(**kw)))
        rows = []
        for mu, c in cases:
            sig = c.n_b * c.c / (math.pi * c.R)
            rp = rotor.rotor_parameters(
                c.R, c.a, sig, c.n_b, c.c, c.eps, c.I_beta, c.M_beta, c.K_beta, c.K1, c.theta_t, 0.0, False, g=c.g
            )
            om = c.Omega
            gam = rotor.lock_number(rp, c.rho)
            f0 = c.rho * math.pi * c.R**2 * (om * c.R) ** 2 * sig * c.a / 2
            T = (
                f0
                * rotor.thrust_coefficient_over_f0(
                    rp, c.mu, c.lam, c.p_w / om, c.theta0, c.B1c, c.a0, c.a1, c.b1, c.a0d / om, c.b1d / om
                )
                - c.n_b * c.M_beta / c.g * c.a0dd
            )
            h, y, q = rotor.hub_wind_forces(
                rp,
                c.mu,
                c.lam,
                c.p_w / om,
                c.q_w / om,
                c.theta0,
                c.A1c,
                c.B1c,
                c.delta,
                c.a0,
                c.a1,
                c.b1,
                c.a0d / om,
                c.a1d / om,
                c.b1d / om,
            )
            dd = rotor.flap_accelerations(
                rp,
                gam,
                om,
                c.mu,
                c.lam,
                c.p_w / om,
                c.q_w / om,
                c.pdot_w,
                c.qdot_w,
                c.theta0,
                c.A1c,
                c.B1c,
                c.n_H,
                c.a0,
                c.a1,
                c.b1,
                c.a0d,
                c.a1d,
                c.b1d,
            )
            ref = loads(c)
            fa = flap_accelerations(c)
            mine = {"T": T, "H": f0 * h, "Y": f0 * y, "Q": f0 * c.R * q, "a1dd": dd[1], "b1dd": dd[2]}
            theirs = {"T": ref["T"], "H": ref["H"], "Y": ref["Y"], "Q": ref["Q"], "a1dd": fa[1], "b1dd": fa[2]}
            rows.append((mu, mine, theirs))
        for k in rows[0][1]:
            scales[k] = math.sqrt(np.mean([r[2][k] ** 2 for r in rows]))
        for mu, mine, theirs in rows:
            for k in mine:
                worst[(k, mu)] = max(worst.get((k, mu), 0.0), abs(mine[k] - theirs[k]) / scales[k])
        big = max(worst.values())
        table = "; ".join(
            f"mu {mu}: " + ", ".join(f"{k} {worst[(k, mu)]:.1e}" for k in rows[0][1]) for mu in (0.1, 0.2, 0.3)
        )
        out.append(
            Check(
                "main rotor (App. C)",
                f"closed forms vs blade-element oracle, hinge offset {eps}",
                "independent numerical blade-element integration (helidyn.verification.blade_element)",
                f"largest relative discrepancy {big:.1e} ({table})",
                f"{tol:g} of each output's RMS ({'round-off' if eps == 0 else 'O(eps^3) terms the closed forms drop'})",
                big < tol,
            )
        )
    return out


def _hover_momentum():
    from helidyn.analysis.trim import trim
    from helidyn.config.loader import load_aircraft
    from helidyn.model.helicopter import Helicopter

    h = Helicopter(load_aircraft())
    r = trim(h, airspeed=0.0)
    ac = h.aircraft
    out = h.outputs(r.x, r.u)
    rho, R_, om = out["rho"], ac.main_rotor.radius, ac.main_rotor.omega
    A = math.pi * R_**2
    T = r.torque_ftlb["thrust_lb"]
    ct = T / (rho * A * (om * R_) ** 2)
    delta = 0.009 + 0.3 * (6 * ct / (ac.main_rotor.solidity * ac.main_rotor.lift_slope)) ** 2
    pred = (T**1.5 / math.sqrt(2 * rho * A) + ac.main_rotor.solidity * delta / 8 * rho * A * (om * R_) ** 3) / 550
    err = r.power_hp["main_rotor"] / pred - 1
    vi = out["vi"]
    vi_m = math.sqrt(T / (2 * rho * A))
    return [
        Check(
            "trim",
            "hover power vs momentum theory plus profile power",
            "ideal induced power T^1.5/sqrt(2 rho A) + sigma delta/8 rho A (Omega R)^3, delta from the paper",
            f"{r.power_hp['main_rotor']:.1f} hp against {pred:.1f} hp ({100 * err:+.2f} %); total with tail rotor "
            f"{r.power_hp['total']:.0f} hp (notes' estimate about 760 hp)",
            "2 % (flapping terms of the closed forms)",
            abs(err) < 0.02,
        ),
        Check(
            "main rotor (App. C)",
            "hover induced velocity",
            "momentum theory sqrt(T/(2 rho A))",
            f"{vi:.4f} ft/s against {vi_m:.4f} ft/s",
            "1e-9 relative",
            abs(vi / vi_m - 1) < 1e-9,
        ),
    ]


def _rigid_body():
    from helidyn.integrate.rk4 import rk4
    from helidyn.model.rigid_body import RigidBody, inertia_tensor

    it, ia, w3, w0 = 100.0, 40.0, 5.0, 0.3
    b = RigidBody(10.0, inertia_tensor(it, it, ia), g=0.0)
    r = rk4(lambda t, x, u: b.derivatives(t, x), RigidBody.state(p=w0, r=w3), 20.0, 1e-3)
    lam = (ia - it) / it * w3
    e1 = float(np.max(np.abs(r.x[:, 3] - w0 * np.cos(lam * r.t))))
    inertia = inertia_tensor(2700.0, 12800.0, 10800.0, ixz=950.0)
    b2 = RigidBody(250.0, inertia, g=0.0)
    r2 = rk4(lambda t, x, u: b2.derivatives(t, x), RigidBody.state(p=0.8, q=0.3, r=-0.5, theta=0.4), 100.0, 2e-3)

    def energy(x):
        w = x[3:6]
        return 0.5 * w @ inertia @ w

    de = max(abs(energy(x) / energy(r2.x[0]) - 1) for x in r2.x[::500])
    return [
        Check(
            "rigid body",
            "torque-free symmetric top",
            "analytic precession p = w0 cos((Ia-It)/It w3 t)",
            f"largest error {e1:.1e} rad/s over 20 s",
            "1e-9 rad/s",
            e1 < 1e-9,
        ),
        Check(
            "rigid body",
            "energy of a torque-free asymmetric body with I_xz",
            "conservation",
            f"relative drift {de:.1e} over 100 s",
            "1e-8",
            de < 1e-8,
        ),
    ]


def _turbulence(quick):
    from helidyn.environment.turbulence import DrydenTurbulence

    dt = 0.05
    t = DrydenTurbulence(dt, seed=11, sigmas=(5.0, 5.0, 5.0), scale_lengths=(500.0, 500.0, 500.0), b_ft=44.0)
    n = 200000 if quick else 1000000
    g = t.run(n, 100.0)
    # effective sample count from the correlation time L/V (first-order u filter: 2 L / V)
    n_eff = n * dt / (2 * 500.0 / 100.0)
    tol = 4.5 * math.sqrt(2.0 / n_eff)
    errs = [float(np.var(g[:, i]) / 25.0 - 1) for i in range(3)]
    return [
        Check(
            "turbulence (MIL-F-8785)",
            "Dryden gust variances u_g, v_g, w_g",
            "sigma^2 of the specification (25 ft^2/s^2 here)",
            ", ".join(f"{n_}: {100 * e:+.1f} %" for n_, e in zip(("u", "v", "w"), errs, strict=False)),
            f"{100 * tol:.1f} % (4.5 standard deviations of the sample variance, {n_eff:.0f} independent samples)",
            all(abs(e) < tol for e in errs),
        )
    ]


def _linear_vs_nonlinear():
    from helidyn.analysis.linearize import linearize_6dof, linearize_full, residualize
    from helidyn.analysis.trim import trim
    from helidyn.config.loader import load_aircraft
    from helidyn.integrate.envelope import Envelope
    from helidyn.model.helicopter import Helicopter
    from helidyn.sim.inputs import ControlInputs, Doublet
    from helidyn.sim.run import linear_response, simulate
    from helidyn.units import FPS_PER_KT

    tr = trim(Helicopter(load_aircraft()), airspeed=60 * FPS_PER_KT)
    inp = ControlInputs(lon=Doublet(start=0.5, amplitude=0.1, width=1.0))
    h = simulate(tr, 4.0, inputs=inp, dt=0.005, envelope=Envelope(ground=False))  # sea level, no ground
    lin = linear_response(linearize_full(tr), h, inp)
    peak = np.max(np.abs(h["q"] - tr.x[X_Q]))
    err = float(np.max(np.abs(lin["q"] - h["q"])) / peak)
    a = linearize_6dof(tr)
    r = residualize(linearize_full(tr))
    scale = np.maximum(np.max(np.abs(a.A), axis=0), 1e-6)
    dres = float(np.max(np.max(np.abs(a.A - r.A), axis=0) / scale))
    return [
        Check(
            "linear model (App. I)",
            "0.1 in longitudinal doublet at 60 kt: pitch rate, linear vs nonlinear",
            "the nonlinear 10-DOF simulation from the same trim",
            f"largest difference {100 * err:.2f} % of the peak",
            "5 % of the peak over 4 s",
            err < 0.05,
        ),
        Check(
            "linear model (App. I)",
            "App. I quasi-static 6-DOF model vs residualized full-order model",
            "the full Jacobian (flapping, rotor speed) with fast states residualized",
            f"largest difference {dres:.1e} of the column scale",
            "2e-3",
            dres < 2e-3,
        ),
    ]


def _external():
    from helidyn.config.loader import load_aircraft

    ac = load_aircraft()
    k1 = ac.tail_rotor.pitch_flap_coupling
    return [
        Check(
            "external reference",
            "AH-1G tail rotor delta3",
            "TM-84281 Table J-1: K1 = tan(30 deg)",
            f"{k1} against {math.tan(math.radians(30)):.4f}",
            "1e-4",
            abs(k1 - math.tan(math.radians(30))) < 1e-4,
        ),
        Check(
            "external reference",
            "AH-1G trim, derivatives, eigenvalues",
            "no published AH-1G data in the sources available (TM-84281's OCR gives no such tables)",
            "not compared: see docs/model.md for the parameters to revisit (shaft tilt) when data is at hand",
            "-",
            True,
        ),
    ]


def validation_record(quick=False):
    """Run every check; returns the list of :class:`Check`."""
    checks: list[Check] = []
    for fn in (
        lambda: _rotor_oracle(quick),
        _hover_momentum,
        _rigid_body,
        lambda: _turbulence(quick),
        _linear_vs_nonlinear,
        _external,
    ):
        t0 = time.perf_counter()
        res = fn()
        for c in res:
            c.seconds = (time.perf_counter() - t0) / len(res)
            c.passed = bool(c.passed)
        checks += res
    return checks


def write_record(checks, output_dir):
    from helidyn import __version__

    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        f"# helidyn {__version__} validation record",
        "",
        "Generated by `helidyn validate`.  Each row compares helidyn with something independent of the code "
        "under test; the matching tests live in `tests/` (see docs/verification.md).",
        "",
        "| area | check | reference | measured | tolerance | result |",
        "|---|---|---|---|---|---|",
    ]
    for c in checks:
        lines.append(
            f"| {c.area} | {c.name} | {c.reference} | {c.measured} | {c.tolerance} | "
            f"{'pass' if c.passed else '**FAIL**'} |"
        )
    (out / "validation.md").write_text("\n".join(lines) + "\n")
    (out / "validation.json").write_text(json.dumps([asdict(c) for c in checks], indent=1))
    return out / "validation.md"
