"""Generalized SCAS (Fig. 4): closed loop = F + G K, schedules, authority, filters, bare aircraft, errors."""

import functools

import numpy as np
import pytest

from helidyn import load_helicopter
from helidyn.analysis.linearize import LinearizationError, linearize_6dof, linearize_full, residualize
from helidyn.analysis.trim import trim
from helidyn.config.scas import ScasError, load_scas, scas_from_dict
from helidyn.integrate.envelope import Envelope
from helidyn.integrate.rk4 import rk4
from helidyn.model.indices import NX, P_SCAS_XREF, X_ACT0, X_P, X_Q, X_U, X_V
from helidyn.sim.events import scas_switch
from helidyn.sim.inputs import ControlInputs, Doublet
from helidyn.sim.run import simulate as _simulate
from helidyn.units import FPS_PER_KT

# These runs start from the sea-level trims of the paper: they fly far from any ground (the
# flight envelope with its ground is tested in test_envelope.py).
simulate = functools.partial(_simulate, envelope=Envelope(ground=False))

KT = FPS_PER_KT
# a full-state feedback (no filters) touching every state column and every control row, plus a cross-feed
NOFILTER = scas_from_dict(
    {
        "scas": {
            "breakpoints_kt": [0.0, 100.0],
            "feedback": {
                "lon": {"q": [-5.0, -4.0], "theta": [-2.0, -1.0], "u": [0.01, 0.02]},
                "lat": {"p": [-2.0, -2.5], "phi": [-1.0, -1.0], "v": [0.01, 0.0]},
                "ped": {"r": [-1.0, -1.5], "v": [-0.01, -0.02]},
                "col": {"w": [-0.02, -0.03]},
            },
            "feedforward": {"ped": {"col": [0.2]}},
        }
    },
    "test",
)


def test_closed_loop_linear_model_equals_f_plus_g_k():
    bare = trim(load_helicopter(), airspeed=60 * KT)
    aug = trim(load_helicopter(scas=NOFILTER), airspeed=60 * KT)
    assert aug.success, aug.message
    lb = linearize_6dof(bare)
    la = linearize_6dof(aug)
    kff, kfb = NOFILTER.gains_at(60 * KT)  # interpolated between 0 and 100 kt
    assert kfb[0, 2] == pytest.approx(-5.0 + 0.6 * 1.0)
    # the augmented trim moves the pilot controls by the cross-feed only: compare with the bare model
    # linearized at the same effective controls (that is the open loop stored with the result)
    ol = la.info["open_loop"]
    assert np.allclose(la.A, ol.A + ol.B @ kfb, atol=1e-12)
    assert np.allclose(la.B, ol.B @ (np.eye(4) + kff), atol=1e-12)
    # and the open loop is the bare aircraft: same matrices within the change of operating point
    assert np.allclose(ol.A, lb.A, atol=0.02 * np.max(np.abs(lb.A)))
    # the full-order model of the augmented aircraft, finite-differenced through the SCAS in the core,
    # residualized to 6 DOF, gives the same closed loop
    lr = residualize(linearize_full(aug))
    scale = np.maximum(np.max(np.abs(la.A), axis=0), 1e-6)
    assert np.all(np.max(np.abs(lr.A - la.A), axis=0) / scale < 3e-3)
    # eigenvalues move accordingly: the closed loop has the eigenvalues of F + G K
    assert np.allclose(np.sort_complex(la.eigenvalues()), np.sort_complex(np.linalg.eigvals(ol.A + ol.B @ kfb)))


def test_nonlinear_small_input_agrees_with_the_closed_loop_model():
    aug = trim(load_helicopter(scas=NOFILTER), airspeed=60 * KT)
    la = linearize_full(aug)
    inp = ControlInputs(lon=Doublet(start=0.5, amplitude=0.1, width=0.5))
    h = simulate(aug, 4.0, inputs=inp, dt=0.005)
    du = np.array([inp(t) for t in h.t])
    y = la.simulate(h.t, du)
    nl = h["q"] - aug.x[X_Q]
    assert np.max(np.abs(y[:, la.index("q")] - nl)) < 0.05 * np.max(np.abs(nl))


def test_example_scas_damps_the_aircraft_and_is_labelled_as_an_example():
    sc = load_scas("ah1g_example")
    assert "example" in sc.name.lower() and sc.has_filters
    bare = linearize_full(trim(load_helicopter(), airspeed=100 * KT))
    aug = linearize_full(trim(load_helicopter(scas=sc), airspeed=100 * KT))
    assert {"act_lon", "act_lat", "act_ped", "wo_r"} <= set(aug.states)
    assert np.max(bare.eigenvalues().real) > np.max(aug.eigenvalues().real) - 1e-3

    def dutch(lm):
        from helidyn.analysis.modes import modes

        return next(m for m in modes(lm) if m.name.startswith("Dutch roll"))

    assert dutch(aug).zeta > dutch(bare).zeta + 0.1
    with pytest.raises(LinearizationError, match="use linearize_full"):
        linearize_6dof(trim(load_helicopter(scas=sc), airspeed=100 * KT))


def test_scas_off_reproduces_the_bare_aircraft_exactly():
    bare = trim(load_helicopter(), airspeed=80 * KT)
    aug = trim(load_helicopter(scas="ah1g_example"), airspeed=80 * KT)
    h_off = aug.helicopter.with_parameters(aug.helicopter.prm.copy()).engage_scas(False)
    x = bare.x.copy()
    x[X_Q] += 0.1
    x[X_V] += 2.0
    assert np.array_equal(
        h_off.derivatives(0.0, x, bare.u)[:X_ACT0], bare.helicopter.derivatives(0.0, x, bare.u)[:X_ACT0]
    )
    assert np.all(h_off.derivatives(0.0, x, bare.u)[X_ACT0:] == 0.0)
    # the augmented trim equals the bare one (no feed-forward in the example)
    assert np.allclose(aug.u, bare.u, atol=1e-9)


def test_schedule_interpolates_and_clamps():
    sc = NOFILTER
    assert sc.gains_at(-10.0)[1][0, 2] == -5.0 and sc.gains_at(0.0)[1][0, 2] == -5.0
    assert sc.gains_at(50 * KT)[1][0, 2] == pytest.approx(-4.5)
    assert sc.gains_at(300 * KT)[1][0, 2] == -4.0
    # the compiled core uses the same schedule: compare its feedback command with the table
    h = load_helicopter(scas=sc)
    tr = trim(h, airspeed=0.0)
    for v_kt in (0.0, 30.0, 100.0, 150.0):
        x = tr.x.copy()
        x[X_U] = v_kt * KT
        x[X_Q] = tr.x[X_Q] + 0.01
        p = tr.helicopter.prm.copy()
        p[P_SCAS_XREF : P_SCAS_XREF + 8] = 0.0
        p[P_SCAS_XREF] = x[X_U]
        from helidyn.model.scas import scas_controls

        xd = np.zeros(NX)
        d = scas_controls(x, tr.u, p, v_kt * KT, 0.0, 0.0, xd, np.zeros(12))
        kff, kfb = sc.gains_at(v_kt * KT)
        e = np.zeros(8)
        e[2] = x[X_Q]
        expect = tr.u[:4] + kff @ tr.u[:4] + kfb @ e
        assert np.allclose(d, expect, atol=1e-12)


def test_authority_limits_saturate():
    sc = load_scas("ah1g_example")
    tr = trim(load_helicopter(scas=sc), airspeed=60 * KT)
    x = tr.x.copy()
    x[X_Q] += 2.0  # a large pitch rate: command -6 * 2 = -12 in, limit 1 in
    xd = tr.helicopter.derivatives(0.0, x, tr.u)
    tau = sc.actuator_tau[0]
    assert xd[X_ACT0] == pytest.approx((-1.0 - x[X_ACT0]) / tau)
    x[X_ACT0] = -1.0  # at the limit the actuator stays there
    assert tr.helicopter.derivatives(0.0, x, tr.u)[X_ACT0] == pytest.approx(0.0, abs=1e-12)


def test_run_time_switching():
    tr = trim(load_helicopter(scas="ah1g_example"), airspeed=60 * KT)
    inp = ControlInputs(lat=Doublet(start=0.2, amplitude=0.2, width=0.25))
    a = simulate(tr, 2.0, inputs=inp, dt=0.01)
    b = simulate(tr, 2.0, inputs=inp, dt=0.01, events=[scas_switch(1.0, False)])
    k = int(1.0 / 0.01)
    assert np.array_equal(a.states()[: k + 1], b.states()[: k + 1])  # identical until the switch
    assert not np.allclose(a["p"][k + 20 :], b["p"][k + 20 :])  # different after it
    assert np.all(np.diff(b["act_lat"][k + 1 :]) == 0.0)  # disengaged: actuator frozen
    x = tr.x.copy()
    x[X_P] += 0.2
    on = rk4(tr.helicopter.derivatives, x, 2.0, 0.01, u=tr.u)
    off_heli = tr.helicopter.with_parameters(tr.helicopter.prm.copy()).engage_scas(True, axes={"lat": False})
    off = rk4(off_heli.derivatives, x, 2.0, 0.01, u=tr.u)
    assert abs(on.x[-1, X_P]) < abs(off.x[-1, X_P])  # the roll damper reduces the roll rate


@pytest.mark.parametrize(
    "d,msg",
    [
        ({"scas": {"feedback": {"lon": {"qq": [1.0]}}}}, "scas.feedback.lon.qq = [1.0]: unknown name"),
        ({"scas": {"feedback": {"tail": {"q": [1.0]}}}}, "scas.feedback.tail"),
        (
            {"scas": {"breakpoints_kt": [0, 50], "feedback": {"lon": {"q": [1.0, 2.0, 3.0]}}}},
            "needs 1 value or one per breakpoint (2)",
        ),
        ({"scas": {"feedback": {"lon": {"q": ["big"]}}}}, "must be a number"),
        ({"scas": {"feedback": {"lon": {"q": [float("nan")]}}}}, "must be a finite number"),
        ({"scas": {"breakpoints_kt": [50, 10]}}, "strictly increasing"),
        ({"scas": {"authority_in": {"lon": -1.0}}}, "must be >= 0"),
        ({"scas": {"washout_tau_s": {"yaw": 1.0}}}, "scas.washout_tau_s.yaw"),
        ({"scas": {"gain": 1}}, "unknown key"),
        ({}, "needs a [scas] table"),
    ],
)
def test_malformed_scas_gives_a_clear_error(d, msg):
    with pytest.raises(ScasError) as e:
        scas_from_dict(d, "my_scas.toml")
    assert str(e.value).startswith("my_scas.toml: ") and msg in str(e.value)


def test_scas_file_errors(tmp_path):
    with pytest.raises(ScasError, match="no such file"):
        load_scas(tmp_path / "nope.toml")
    (tmp_path / "bad.toml").write_text("[scas\n")
    with pytest.raises(ScasError, match="not valid TOML"):
        load_scas(tmp_path / "bad.toml")
