"""Seeded Dryden turbulence generator: the stepper class over the MIL-F-8785C model.

:class:`DrydenTurbulence` draws gusts (u_g, v_g, w_g, p_g, q_g, r_g) step by step for a
simulation: scale lengths and intensities from :mod:`helidyn.environment.dryden_spec`, the
filters and their exact discretisation from :mod:`helidyn.environment.dryden_filter` (state
list, noise normalisation and the sign of the rate gusts are documented there), mean wind in
:mod:`helidyn.environment.wind`.  The equations are collected in docs/equations 9.2.  Units
throughout: ft, ft/s, s, rad.

Hover and low speed
-------------------
The frozen-field (Taylor) hypothesis needs an airspeed large compared with the gust rms and the
mean wind; it fails at hover (docs/equations 9.2).  Here the filters are evaluated at
V_eff = max(V, v_min) with a floor v_min (default 10 ft/s): near hover the field is swept past
the aircraft at v_min, which keeps the intensities at their specified values with very slow
(long correlation time) gusts.  This is a convention, not physics; switch the model off
(``enabled = False``) or use a hover-specific model (CETI, rotating-frame turbulence) if hover
turbulence matters.
"""

from __future__ import annotations

import numpy as np

from helidyn.environment._checks import _invalid, _nonneg, _positive, _real, _triple
from helidyn.environment.dryden_filter import (
    CHANNEL_STATES,
    GUST_NAMES,
    INPUT_NAMES,
    N_OUTPUTS,
    N_STATES,
    STATE_NAMES,
    dryden_continuous,
    dryden_discrete_cholesky,
    dryden_initial_state,
    dryden_output_matrix,
    dryden_run,
)
from helidyn.environment.dryden_spec import (
    DrydenParameters,
    _resolve_severity,
    dryden_parameters,
    severity_numbers,
)

__all__ = [
    "DEFAULT_V_MIN_FPS",
    "DrydenTurbulence",
]

DEFAULT_V_MIN_FPS = 10.0


class DrydenTurbulence:
    """Seeded Dryden turbulence generator (MIL-F-8785C filters, docs/equations 9.2).

    Parameters
    ----------
    dt : time step, s (> 0).  The discretisation is exact, so dt only sets the sampling.
    seed : int, ``numpy.random.SeedSequence`` or None (fresh entropy, kept in
        ``seed_sequence`` so the run can be repeated).  Four generators, one per noise channel
        (u, v, w, p), are spawned from one SeedSequence, so a seed value gives bit-identical
        gusts and the channels are independent.  (A SeedSequence *object* spawns new children
        each time it is used, as numpy intends; pass the seed value to repeat a run.)
        The turbulence seed is separate from any other random input of a simulation.
    severity, w20_fps : altitude-dependent intensities through :func:`dryden_parameters`.
    sigmas : (sigma_u, sigma_v, sigma_w) in ft/s; fixes the intensities (overrides severity).
    scale_lengths : (L_u, L_v, L_w) in ft; fixes the scale lengths (otherwise from altitude).
    h_agl_ft : default height above ground for :meth:`step` when it is given none.
    b_ft : rotor-size length b of the p/q/r filters, ft; default 2 * rotor_radius_ft.
    rotor_radius_ft : main-rotor radius, ft.  One of ``b_ft`` and ``rotor_radius_ft`` is
        required; :meth:`for_aircraft` takes the radius from a loaded configuration.
    v_min_fps : airspeed floor of the frozen-field filters (default 10 ft/s), see module docstring.
    enabled : off gives exact zeros, freezes the state and consumes no random numbers.
    stationary_start : draw the initial state from the stationary distribution (default), so the
        statistics hold from the first step; False starts from rest.

    Gusts are in turbulence axes, taken aligned with the body axes (customary when the Dryden
    model is driven by the airspeed V; the 8785C low-altitude model strictly uses mean-wind axes).
    Combine them as: air-relative velocity = body velocity - (u_g, v_g, w_g), air-relative rates
    = body rates - (p_g, q_g, r_g) (:mod:`helidyn.environment.dryden_filter`, "Sign of the rate
    gusts").
    """

    gust_names = GUST_NAMES
    state_names = STATE_NAMES
    input_names = INPUT_NAMES
    _CHUNK = 1024  # rows of noise drawn per refill; fixed, so the stream never depends on use

    def __init__(
        self,
        dt,
        *,
        seed=None,
        severity=None,
        w20_fps=None,
        sigmas=None,
        scale_lengths=None,
        h_agl_ft=None,
        b_ft=None,
        rotor_radius_ft=None,
        v_min_fps=DEFAULT_V_MIN_FPS,
        enabled=True,
        stationary_start=True,
    ):
        self.dt = _positive("dt", dt, "a finite time step > 0 (s)")
        self.v_min_fps = _positive("v_min_fps", v_min_fps, "a finite airspeed floor > 0 (ft/s)")
        if b_ft is None:
            if rotor_radius_ft is None:
                raise _invalid(
                    "rotor_radius_ft",
                    rotor_radius_ft,
                    "give the main-rotor radius in ft (or b_ft), e.g. DrydenTurbulence.for_aircraft(aircraft, dt, ...)",
                )
            self.b_ft = 2.0 * _positive("rotor_radius_ft", rotor_radius_ft, "a finite rotor radius > 0 (ft)")
        else:
            self.b_ft = _positive("b_ft", b_ft, "a finite rotor-size length > 0 (ft)")
        self._sigmas = None if sigmas is None else _triple("sigmas", sigmas, _nonneg, "a finite intensity >= 0 (ft/s)")
        self._lengths = (
            None
            if scale_lengths is None
            else _triple("scale_lengths", scale_lengths, _positive, "a finite scale length > 0 (ft)")
        )
        self._h_default = (
            None if h_agl_ft is None else _real("h_agl_ft", h_agl_ft, "a finite height above ground in ft")
        )
        self._severity = severity
        self._w20 = w20_fps
        _resolve_severity(severity)  # fail early on an unknown name
        if w20_fps is not None:
            _nonneg("w20_fps", w20_fps, "a finite wind speed at 20 ft AGL >= 0 (ft/s)")
        if self._sigmas is None or self._lengths is None:
            if severity is None and w20_fps is None:
                raise _invalid(
                    "severity",
                    severity,
                    "give sigmas and scale_lengths, or a severity / w20_fps for the altitude-dependent values",
                )
            if self._h_default is not None:
                self._resolve(self._h_default)  # fail early, e.g. a POE row missing aloft
        self.enabled = bool(enabled)
        self.stationary_start = bool(stationary_start)
        if isinstance(seed, np.random.SeedSequence):
            self.seed_sequence = seed
        else:
            self.seed_sequence = np.random.SeedSequence(seed)
        self._children = self.seed_sequence.spawn(4)
        self._cache_key = None
        self._cache_c_key = None
        self.reset()

    @classmethod
    def for_aircraft(cls, aircraft, dt, **kwargs) -> DrydenTurbulence:
        """Generator with b = 2R of a loaded configuration (``aircraft.main_rotor.radius``)."""
        kwargs.setdefault("rotor_radius_ft", aircraft.main_rotor.radius)
        return cls(dt, **kwargs)

    # ---- parameters
    def _resolve(self, h_agl_ft) -> DrydenParameters:
        if self._sigmas is not None and self._lengths is not None:
            return DrydenParameters(*self._lengths, *self._sigmas)
        h = self._h_default if h_agl_ft is None else h_agl_ft
        if h is None:
            raise _invalid(
                "h_agl_ft", h_agl_ft, "a finite height above ground in ft (needed for altitude-dependent turbulence)"
            )
        p = dryden_parameters(h, self._w20, self._severity)
        L = p[:3] if self._lengths is None else self._lengths
        s = p[3:] if self._sigmas is None else self._sigmas
        return DrydenParameters(*L, *s)

    def parameters(self, h_agl_ft=None) -> DrydenParameters:
        """Scale lengths and intensities in use at h_agl_ft (ft AGL)."""
        return self._resolve(h_agl_ft)

    def _matrices(self, V, p):
        Ve = max(V, self.v_min_fps)
        key = (Ve, p.L_u, p.L_v, p.L_w, self.b_ft, self.dt)
        if key != self._cache_key:
            self._Phi, self._G = np.empty((N_STATES, N_STATES)), np.empty((N_STATES, N_STATES))
            dryden_discrete_cholesky(Ve, p.L_u, p.L_v, p.L_w, self.b_ft, self.dt, self._Phi, self._G)
            self._cache_key = key
        ckey = (p.sigma_u, p.sigma_v, p.sigma_w, p.L_w, self.b_ft)
        if ckey != self._cache_c_key:
            self._C = dryden_output_matrix(p.sigma_u, p.sigma_v, p.sigma_w, p.L_w, self.b_ft)
            self._cache_c_key = ckey
        return self._Phi, self._G, self._C

    # ---- noise stream
    def reset(self, seed=None):
        """Back to the initial state and the start of the noise streams (or a new seed)."""
        if seed is not None:
            self.seed_sequence = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
            self._children = self.seed_sequence.spawn(4)
        # generate_state is pure, so rebuilding from the same children restarts each stream
        self._rngs = [np.random.Generator(np.random.PCG64(c)) for c in self._children]
        self._buf = np.empty((0, N_STATES))
        self._pos = 0
        self._x = np.zeros(N_STATES)
        self._need_init = self.stationary_start
        self.n_steps = 0

    def _noise(self, n):
        """n rows of N(0, I_8): columns 0 / 1-3 / 4-6 / 7 from the u / v / w / p generators."""
        out = np.empty((n, N_STATES))
        filled = 0
        while filled < n:
            if self._pos == self._buf.shape[0]:
                buf = np.empty((self._CHUNK, N_STATES))
                for rng, cols in zip(self._rngs, CHANNEL_STATES.values(), strict=False):
                    buf[:, cols[0] : cols[-1] + 1] = rng.standard_normal((self._CHUNK, len(cols)))
                self._buf, self._pos = buf, 0
            take = min(n - filled, self._buf.shape[0] - self._pos)
            out[filled : filled + take] = self._buf[self._pos : self._pos + take]
            self._pos += take
            filled += take
        return out

    def _initialise(self, p):
        # One noise row sets the state from the stationary distribution (V-independent).
        self._x = np.empty(N_STATES)
        dryden_initial_state(p.L_u, p.L_v, p.L_w, self.b_ft, self._noise(1)[0], self._x)
        self._need_init = False

    # ---- stepping
    def _check_v(self, V):
        return _nonneg("V", V, "a finite airspeed magnitude >= 0 (ft/s), relative to the (mean) air mass")

    def step(self, V, h_agl=None) -> np.ndarray:
        """Advance one step dt at airspeed V (ft/s) and height h_agl (ft AGL); return the gusts.

        Returns (u_g, v_g, w_g, p_g, q_g, r_g) in ft/s and rad/s at the end of the step.  V is the
        speed relative to the mean air mass, without the gust (avoids an algebraic loop);
        below ``v_min_fps`` the floor is used.
        """
        V = self._check_v(V)
        if not self.enabled:
            return np.zeros(N_OUTPUTS)
        p = self._resolve(h_agl)
        Phi, G, C = self._matrices(V, p)
        if self._need_init:
            self._initialise(p)
        y = dryden_run(self._x, Phi, G, C, self._noise(1))
        self.n_steps += 1
        return y[0]

    def run(self, n_steps, V, h_agl=None) -> np.ndarray:
        """``n_steps`` steps at constant V and h; bit-identical to as many :meth:`step` calls."""
        n = int(n_steps)
        if n != n_steps or n < 0:
            raise _invalid("n_steps", n_steps, "an integer >= 0")
        V = self._check_v(V)
        if not self.enabled:
            return np.zeros((n, N_OUTPUTS))
        p = self._resolve(h_agl)
        Phi, G, C = self._matrices(V, p)
        if self._need_init and n > 0:
            self._initialise(p)
        y = dryden_run(self._x, Phi, G, C, self._noise(n))
        self.n_steps += n
        return y

    # ---- the compiled simulation loop (helidyn.integrate.loop) steps the same filter from data
    def loop_data(self):
        """The numbers the compiled loop needs, or None if a height may lack its law (then the
        run steps this object from Python, which raises a clear error where that happens).

        Returns ``(config, sigma_row, state)``: config = (b, dt, v_min, W20, L_u, L_v, L_w,
        sigma_u, sigma_v, sigma_w, stationary_start) with NaN for what comes from the height
        law; sigma_row the POE chart row (NaN without one); state = (need_init, enabled, n_steps)
        followed by the 8 filter states.
        """
        fixed_l = self._lengths is not None
        fixed_s = self._sigmas is not None
        w20, row = severity_numbers(self._severity, self._w20)
        if not (fixed_l and fixed_s) and (np.isnan(w20) or np.isnan(row[0])):
            return None
        config = np.array(
            [
                self.b_ft,
                self.dt,
                self.v_min_fps,
                w20,
                *(self._lengths if fixed_l else (np.nan,) * 3),
                *(self._sigmas if fixed_s else (np.nan,) * 3),
                float(self.stationary_start),
            ]
        )
        state = np.concatenate(([float(self._need_init), float(self.enabled), float(self.n_steps)], self._x))
        return config, row, state

    def draw_noise(self, n):
        """The next ``n`` rows of the noise streams (N(0, I_8)); :meth:`return_noise` gives back
        the rows a run did not use, so the streams continue exactly where the run stopped."""
        return self._noise(n)

    def return_noise(self, rows, state):
        """Put unused noise ``rows`` back at the head of the streams and take the loop's ``state``
        (the layout of :meth:`loop_data`)."""
        rest = self._buf[self._pos :]
        self._buf, self._pos = np.concatenate((np.asarray(rows, dtype=float).reshape(-1, N_STATES), rest)), 0
        self._need_init = bool(state[0] > 0.5)
        self.enabled = bool(state[1] > 0.5)
        self.n_steps = int(state[2])
        self._x = np.array(state[3:], dtype=float)

    @property
    def state(self) -> np.ndarray:
        """Copy of the 8 filter states (order ``state_names``)."""
        return self._x.copy()

    # ---- linearisation
    def state_space(self, V, h_agl=None):
        """Continuous-time disturbance model (A, B, C) at airspeed V (ft/s), height h (ft AGL).

        dx/dt = A x + B eta, gust = C x (D = 0), eta unit-intensity white noise (4 channels,
        ``input_names``), gust order ``gust_names``.  In a linear aircraft model the gust enters
        as a perturbation of the air-relative state: u_air = u - u_g, ..., q_air = q - q_g, so
        the aircraft's disturbance matrix is minus its velocity/rate derivative columns times C.
        V is floored at ``v_min_fps`` as in :meth:`step`.
        """
        V = self._check_v(V)
        p = self._resolve(h_agl)
        A, B = dryden_continuous(max(V, self.v_min_fps), p.L_u, p.L_v, p.L_w, self.b_ft)
        C = dryden_output_matrix(p.sigma_u, p.sigma_v, p.sigma_w, p.L_w, self.b_ft)
        return A, B, C
