"""Linear models: step convergence, structure, linear vs nonlinear, residualization."""

import math

import numpy as np
import pytest

from helidyn import load_helicopter
from helidyn.analysis.linearize import (
    STEP,
    LinearizationError,
    derivative_table,
    linearize_6dof,
    linearize_full,
    residualize,
)
from helidyn.analysis.modes import modes
from helidyn.analysis.trim import trim
from helidyn.integrate.rk4 import rk4
from helidyn.model import state
from helidyn.units import FPS_PER_KT

HELI = load_helicopter()


@pytest.fixture(scope="module")
def trims():
    return {kt: trim(HELI, airspeed=kt * FPS_PER_KT) for kt in (0, 60, 100)}


@pytest.mark.parametrize("kt,tol", [(60, 1e-4), (100, 1e-4), (0, 1e-2)])
def test_central_differences_converge_when_the_step_is_halved(trims, kt, tol):
    """Halving every perturbation changes each matrix column by less than ``tol`` of its scale.

    In forward flight the model is smooth and the change (3/4 of the O(h^2) error of the default
    step) is below 1e-5.  In hover the paper's downwash fits grow linearly with the wake angle,
    which grows with |mu|: the in-plane velocity columns (u, v) have a slope kink at hover and the
    central difference returns the mean of the two one-sided slopes; it then changes by up to
    0.7 % of the column scale with the step (measured), hence the looser bound there."""
    a = linearize_6dof(trims[kt])
    half = {k: v / 2 for k, v in STEP.items()}
    b = linearize_6dof(trims[kt], steps=half)
    for M1, M2 in ((a.A, b.A), (a.B, b.B)):
        scale = np.maximum(np.max(np.abs(M1), axis=0), 1e-6)
        err = np.max(np.abs(M1 - M2), axis=0) / scale
        assert np.all(err < tol), err


def test_known_structure_at_cruise(trims):
    d = derivative_table(linearize_6dof(trims[100]))
    assert d["Xu"][0] < 0 and d["Zw"][0] < 0 and d["Mq"][0] < 0
    assert d["Lp"][0] < 0 and d["Nr"][0] < 0
    assert d["Z_col"][0] < 0 and d["M_lon"][0] > 0 and d["L_lat"][0] > 0 and d["N_ped"][0] > 0
    # in symmetric straight flight the longitudinal-lateral coupling is small against the direct terms,
    # except the rotor's: compare M_v, Z_v, X_v against the direct Z_w ... (normalised by state scales)
    lm = linearize_6dof(trims[100])
    A = lm.A
    assert abs(A[1, 4]) < 0.1 * abs(A[1, 1])  # Z_v << Z_w
    assert abs(A[2, 4]) < 0.2 * abs(A[2, 1]) + 1e-3  # M_v small against M_w


def test_hover_heave_eigenvalue_close_to_zw(trims):
    lm = linearize_6dof(trims[0])
    zw = derivative_table(lm)["Zw"][0]
    ev = lm.eigenvalues()
    closest = ev[np.argmin(np.abs(ev - zw))]
    assert abs(closest - zw) < 0.2 * abs(zw)


@pytest.mark.parametrize("kt", [0, 60, 100])
def test_residualized_full_order_model_agrees_with_appendix_i(trims, kt):
    a = linearize_6dof(trims[kt])
    r = residualize(linearize_full(trims[kt]))
    scale = np.maximum(np.max(np.abs(a.A), axis=0), 1e-6)
    assert np.all(np.max(np.abs(a.A - r.A), axis=0) / scale < 2e-3)
    bscale = np.maximum(np.max(np.abs(a.B), axis=0), 1e-6)
    assert np.all(np.max(np.abs(a.B - r.B), axis=0) / bscale < 2e-3)


def _nonlinear_doublet(tr, t, amp, axis):
    h = tr.helicopter

    def u(tt, x):
        uu = tr.u.copy()
        uu[axis] += amp if 0.5 <= tt < 1.5 else (-amp if 1.5 <= tt < 2.5 else 0.0)
        return uu

    return rk4(h.derivatives, tr.x, t, 0.005, u=u)


@pytest.mark.parametrize("kt,axis,tol", [(0, 0, 0.08), (0, 2, 0.08), (60, 0, 0.05), (60, 2, 0.05), (100, 1, 0.05)])
def test_small_input_linear_matches_nonlinear(trims, kt, axis, tol):
    """0.1 in doublet: the full-order linear model tracks the nonlinear simulation over 4 s within
    ``tol`` of the peak response of the same kind (velocities against the largest velocity peak,
    rates against the largest rate peak).  Measured: <= 5.3 % at hover, <= 1.8 % at 60-100 kt.  What remains
    is physics a linear model cannot hold: at hover the downwash fits grow with |mu| (slope kink in
    the wake angle), so off-axis responses such as w after a longitudinal input are partly
    quadratic; and the quadratic growth of the unstable hover modes."""
    tr = trims[kt]
    amp, T = 0.1, 4.0
    res = _nonlinear_doublet(tr, T, amp, axis)
    lf = linearize_full(tr)
    du = np.zeros((len(res.t), 4))
    du[:, axis] = np.where((res.t >= 0.5) & (res.t < 1.5), amp, np.where((res.t >= 1.5) & (res.t < 2.5), -amp, 0.0))
    y = lf.simulate(res.t, du)
    for group in (("u", "v", "w"), ("p", "q", "r")):
        nl = {n: res.x[:, state.index(n)] - tr.x[state.index(n)] for n in group}
        peak = max(np.max(np.abs(v)) for v in nl.values())
        for n in group:
            err = np.max(np.abs(y[:, lf.index(n)] - nl[n]))
            assert err < tol * peak, (n, err, peak)


def test_turning_trim_is_refused_by_the_appendix_i_model():
    tr = trim(HELI, airspeed=80 * FPS_PER_KT, turn_rate=math.radians(6.0))
    assert tr.success, tr.message
    with pytest.raises(LinearizationError, match="zero angular rates"):
        linearize_6dof(tr)
    lf = linearize_full(tr)  # the general method handles it
    assert np.all(np.isfinite(lf.A))


def test_modes_have_names_and_characteristics(trims):
    ms = modes(linearize_full(trims[60]))
    names = [m.name for m in ms]
    assert any(n.startswith("Dutch roll") for n in names)
    assert any(n.startswith("roll subsidence") for n in names)
    assert any(n.startswith("phugoid") for n in names)
    assert any(n.startswith("flapping") for n in names)
    for m in ms:
        assert m.wn >= 0 and -1 <= m.zeta <= 1
        if m.eigenvalue.real < 0:
            assert m.time_to_half == pytest.approx(math.log(2) / -m.eigenvalue.real)


def test_statespace_and_savemat(trims, tmp_path):
    lm = linearize_6dof(trims[60])
    from helidyn.io.matfile import save_linear_model

    save_linear_model(lm, tmp_path / "lin.mat")
    from scipy.io import loadmat

    d = loadmat(tmp_path / "lin.mat")
    assert np.allclose(d["F"], lm.A) and np.allclose(d["G"], lm.B)
    pytest.importorskip("control")
    ss = lm.to_statespace()
    assert np.allclose(np.sort_complex(ss.poles()), np.sort_complex(lm.eigenvalues()))


def test_frequency_response_and_bode(trims, tmp_path):
    from helidyn.analysis.linearize import frequency_response
    from helidyn.io.plots import bode_plot

    lm = linearize_6dof(trims[60])
    # at low frequency the pitch-rate response to a longitudinal step tends to the DC gain -C A^-1 B
    h = frequency_response(lm, "q", "lon", [1e-6])
    dc = (-np.linalg.solve(lm.A, lm.B))[lm.index("q"), 0]
    assert h[0].real == pytest.approx(dc, rel=1e-4, abs=1e-9)
    # at high frequency q/lon ~ M_lon / (j w)
    w = 500.0
    h = frequency_response(lm, "q", "lon", [w])[0]
    assert abs(h) == pytest.approx(abs(lm.B[lm.index("q"), 0]) / w, rel=0.02)
    png = bode_plot(lm, [("q", "lon"), ("p", "lat")], tmp_path / "b.png")
    assert (tmp_path / "b.png").stat().st_size > 20000 and png
