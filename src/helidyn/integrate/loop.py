"""The compiled simulation loop: the one RK4 with the environment and scheduled events read as data.

:func:`run_chunk` advances a run over a stretch of steps entirely in compiled code: each step it

1. applies the events scheduled for it (``prm[slot] = value``, e.g. SCAS engage/disengage, or
   turbulence on/off: :mod:`helidyn.sim.events`),
2. evaluates the mean-wind profile at the height above ground (:func:`helidyn.environment.wind.log_profile_speed`),
3. steps the Dryden filters at the speed relative to the mean air mass and that height
   (:mod:`helidyn.environment.dryden_filter`, :mod:`helidyn.environment.dryden_spec`, from the
   pre-drawn noise rows of the run's :class:`~helidyn.environment.turbulence.DrydenTurbulence`),
4. evaluates the model (with its outputs on output steps only, every ``every`` steps), checks the
   state against the flight envelope (:func:`helidyn.integrate.envelope.envelope_check`) and takes
   the RK4 step (:mod:`helidyn.integrate.rk4` kernels, controls and gusts held over the step).

This is exactly what the reference loop of :func:`helidyn.sim.run.simulate` (``_force_python``)
does in Python with the same compiled pieces; tests/integration/test_compiled_run.py checks the two
agree.  Nothing is allocated per step except when the turbulence intensities (or L_w) change and
its output matrix is rebuilt (:func:`~helidyn.environment.dryden_filter.dryden_output_matrix`); the
discretisation, which the airspeed changes every step
(:func:`~helidyn.environment.dryden_filter.dryden_discrete_cholesky`), writes into the run's arrays.
"""

from __future__ import annotations

import numpy as np

from helidyn._jit import entry, njit
from helidyn.environment.dryden_filter import (
    dryden_discrete_cholesky,
    dryden_initial_state,
    dryden_output_matrix,
    dryden_step,
)
from helidyn.environment.dryden_spec import dryden_parameters_core
from helidyn.environment.wind import log_profile_speed, wind_ned
from helidyn.integrate.batch import model_rk4
from helidyn.integrate.envelope import INSIDE, envelope_check
from helidyn.model.assembly import derivatives_core, derivatives_state, mean_air_speed
from helidyn.model.indices import NU, P_WIND_D, P_WIND_E, P_WIND_N, X_ZD

#: event slot meaning "turbulence on (value 1) / off (value 0)"; other slots index the parameter vector
EVENT_TURBULENCE = -1

# layout of the environment vector ``env``
ENV_WIND_LOG, ENV_WIND_SPEED, ENV_WIND_FROM, ENV_Z0, ENV_H_MIN, ENV_H_MAX, ENV_GROUND, ENV_TURBULENCE = range(8)
N_ENV = 8
# layout of the turbulence state vector (DrydenTurbulence.loop_data): flags, then the 8 filter states
TS_NEED_INIT, TS_ENABLED, TS_STEPS, TS_X = 0, 1, 2, 3
# layout of the turbulence configuration vector (DrydenTurbulence.loop_data)
TC_B, TC_DT, TC_VMIN, TC_W20, TC_L, TC_SIGMA = 0, 1, 2, 3, 4, 7
# status returned by run_chunk
OK, DIVERGED, OUTSIDE = 0, 1, 2


@njit(inline="always")
def _store_row(r, x, u, diag, k, xs, us_out, diags, rows_k):
    """Row ``r`` of the output blocks: state, controls with gusts, model outputs, step number."""
    for i in range(x.size):
        xs[r, i] = x[i]
    for i in range(u.size):
        us_out[r, i] = u[i]
    for i in range(diags.shape[1]):
        diags[r, i] = diag[i]
    rows_k[r] = k


@njit(nrt=True)
def _turbulence(v, h, tcfg, trow, ts, Phi, G, C, key, noise, npos, tx, tn, gust):
    """One step of the run's Dryden generator (DrydenTurbulence.step with the same numbers):
    gusts into ``gust``; returns the next noise row."""
    L_u, L_v, L_w, s_u, s_v, s_w = dryden_parameters_core(h, tcfg[TC_W20], trow)
    if not np.isnan(tcfg[TC_L]):
        L_u, L_v, L_w = tcfg[TC_L], tcfg[TC_L + 1], tcfg[TC_L + 2]
    if not np.isnan(tcfg[TC_SIGMA]):
        s_u, s_v, s_w = tcfg[TC_SIGMA], tcfg[TC_SIGMA + 1], tcfg[TC_SIGMA + 2]
    ve = max(v, tcfg[TC_VMIN])
    b = tcfg[TC_B]
    if key[0] == 0.0 or key[1] != ve or key[2] != L_u or key[3] != L_v or key[4] != L_w:
        dryden_discrete_cholesky(ve, L_u, L_v, L_w, b, tcfg[TC_DT], Phi, G)
        key[0], key[1], key[2], key[3], key[4] = 1.0, ve, L_u, L_v, L_w
    if key[5] == 0.0 or key[6] != s_u or key[7] != s_v or key[8] != s_w or key[9] != L_w:
        Cn = dryden_output_matrix(s_u, s_v, s_w, L_w, b)
        for i in range(Cn.shape[0]):
            for j in range(Cn.shape[1]):
                C[i, j] = Cn[i, j]
        key[5], key[6], key[7], key[8], key[9] = 1.0, s_u, s_v, s_w, L_w
    if ts[TS_NEED_INIT] > 0.5:
        dryden_initial_state(L_u, L_v, L_w, b, noise[npos], tx)
        npos += 1
        ts[TS_NEED_INIT] = 0.0
    dryden_step(tx, Phi, G, C, noise[npos], tn, gust)
    ts[TS_STEPS] += 1.0
    return npos + 1


# fastmath off: the RK4 arithmetic exactly as numpy does it (helidyn.integrate.rk4.rk4); nogil: the
# history writer (helidyn.sim.output) encodes the previous block meanwhile
_A1, _A2, _I1 = "float64[::1]", "float64[:, ::1]", "int64[::1]"
#: run_chunk's signature in the ahead-of-time module (the argument kinds in order)
_RUN_CHUNK = "UniTuple(int64, 5)({})".format(
    ", ".join(
        [_A1, _A2, _A1, "float64"]
        + ["int64"] * 4
        + [_A1, _A1, _I1, _I1, _A1, _I1, _A1, _A1, _A1, _A1, _A2, _A2, _A2, _A1, _A2, _A2, _A2, _A2, _I1, _A2, _A1, _A1]
    )
)


@entry(_RUN_CHUNK)
@njit(nrt=True, fastmath=False, nogil=True)
def run_chunk(
    x,
    us,
    prm,
    dt,
    k0,
    kstop,
    n_total,
    every,
    limits,
    envlim,
    ev_k,
    ev_slot,
    ev_val,
    evp,
    env,
    tcfg,
    trow,
    ts,
    Phi,
    G,
    C,
    key,
    noise,
    xs,
    us_out,
    diags,
    rows_k,
    work,
    diag,
    u,
):
    """Steps k0 .. kstop - 1 of a run of ``n_total`` steps (k = n_total evaluates the last row only).

    ``x`` (the state at step k0) is advanced in place; ``us[k - k0]`` holds the pilot's controls of
    step k; ``prm`` is the run's own parameter vector (events and the wind write into it).  Rows go
    to ``xs``, ``us_out`` (controls with the gusts), ``diags`` and ``rows_k`` (their step numbers)
    at every ``every``-th step and the last one.  ``evp[0]`` is the next event; ``ts`` the
    turbulence state (its 8 filter states at TS_X on); ``noise`` the rows it draws from.

    Returns ``(status, code, k, rows, npos)``: status OK with k = kstop; OUTSIDE with k the step whose
    state (``x``, its row stored) is outside the envelope ``envlim``
    (:meth:`~helidyn.integrate.envelope.Envelope.array`) and ``code`` the limit
    (:func:`~helidyn.integrate.envelope.envelope_check`); or DIVERGED with k the step whose result
    left the runaway limits (``work[5]`` holds that state, x the last good one, its row stored);
    ``rows`` rows written; ``npos`` noise rows used.
    """
    nx = x.size
    k1, k2, k3, k4, xt, xn = work[0], work[1], work[2], work[3], work[4], work[5]
    tx = ts[TS_X:]
    tn = np.empty(tx.size)
    gust = u[NU:]
    has_turb = env[ENV_TURBULENCE] > 0.5
    wind_log = env[ENV_WIND_LOG] > 0.5
    nev = ev_k.size
    npos = 0
    r = 0
    for k in range(k0, kstop):
        while evp[0] < nev and ev_k[evp[0]] <= k:
            e = evp[0]
            if ev_slot[e] == EVENT_TURBULENCE:
                ts[TS_ENABLED] = ev_val[e]
            else:
                prm[ev_slot[e]] = ev_val[e]
            evp[0] = e + 1
        if wind_log or has_turb:
            h_agl = max(-x[X_ZD] - env[ENV_GROUND], 0.0)
            if wind_log:
                w = log_profile_speed(h_agl, env[ENV_WIND_SPEED], env[ENV_Z0], env[ENV_H_MIN], env[ENV_H_MAX])
                prm[P_WIND_N], prm[P_WIND_E], prm[P_WIND_D] = wind_ned(w, env[ENV_WIND_FROM])
            if has_turb:
                if ts[TS_ENABLED] > 0.5:
                    v = mean_air_speed(x, prm)
                    npos = _turbulence(v, max(h_agl, 10.0), tcfg, trow, ts, Phi, G, C, key, noise, npos, tx, tn, gust)
                else:
                    for i in range(gust.size):
                        gust[i] = 0.0
        for i in range(NU):
            u[i] = us[k - k0, i]
        t = k * dt
        store = k % every == 0 or k == n_total
        if store:
            derivatives_core(t, x, u, prm, k1, diag)
        else:
            derivatives_state(t, x, u, prm, k1, diag)
        code = envelope_check(x, diag, prm, envlim)
        if store or code != INSIDE:
            if not store:  # the loads are there; the outputs of the row need the full evaluation
                derivatives_core(t, x, u, prm, k1, diag)
            _store_row(r, x, u, diag, k, xs, us_out, diags, rows_k)
            r += 1
        if code != INSIDE:
            return OUTSIDE, code, k, r, npos
        if k == n_total:
            return OK, INSIDE, k + 1, r, npos
        model_rk4(t, x, u, prm, dt, k1, k2, k3, k4, xt, diag, xn)
        bad = False
        for i in range(nx):
            v = xn[i]
            if not np.isfinite(v) or abs(v) > limits[i]:
                bad = True
        if bad:
            if not store:  # keep the last good state as the history's last row
                derivatives_core(t, x, u, prm, k1, diag)
                _store_row(r, x, u, diag, k, xs, us_out, diags, rows_k)
                r += 1
            return DIVERGED, INSIDE, k, r, npos
        for i in range(nx):
            x[i] = xn[i]
    return OK, INSIDE, kstop, r, npos
