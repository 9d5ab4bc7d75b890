"""Every figure helidyn draws: trim sweeps, Bode plots, nonlinear runs with the linear overlay.

Drawn on :class:`matplotlib.figure.Figure` objects with the Agg canvas, never through pyplot's global
state, so the caller's backend (a notebook's, a GUI's) is left alone and no window opens.  Each
function writes one PNG and returns its path.
"""

from __future__ import annotations

import numpy as np

from helidyn.analysis.linearize import frequency_response
from helidyn.model.indices import CONTROL_NAMES
from helidyn.units import DEG_PER_RAD


def _figure(figsize):
    from matplotlib.figure import Figure

    return Figure(figsize=figsize)


def plot_sweep(res, path, xcol="airspeed_kt", xlabel="airspeed (kt)"):
    """Controls (% travel), attitudes, flapping and power against the swept variable, one PNG."""
    ok = np.array([r["success"] for r in res.rows], dtype=bool)
    x = res.column(xcol)
    fig = _figure((10, 7.5))
    ax = fig.subplots(2, 2, sharex=True)
    for k, lab in (
        ("lon_pct", "long. cyclic"),
        ("col_pct", "collective"),
        ("lat_pct", "lat. cyclic"),
        ("ped_pct", "pedals"),
    ):
        ax[0, 0].plot(x[ok], res.column(k)[ok], ".-", label=lab)
    ax[0, 0].set_ylabel("control position (% of travel)")
    ax[0, 0].legend(fontsize=8)
    for k, lab in (("theta_deg", "pitch theta"), ("phi_deg", "roll phi")):
        ax[0, 1].plot(x[ok], res.column(k)[ok], ".-", label=lab)
    ax[0, 1].set_ylabel("attitude (deg)")
    ax[0, 1].legend(fontsize=8)
    for k, lab in (
        ("a1_deg", "a1 (hub-wind, aft)"),
        ("b1_deg", "b1 (hub-wind)"),
        ("a1s_deg", "a1s (hub-body)"),
        ("b1s_deg", "b1s (hub-body)"),
    ):
        ax[1, 0].plot(x[ok], res.column(k)[ok], ".-", label=lab)
    ax[1, 0].set_ylabel("flapping (deg)")
    ax[1, 0].legend(fontsize=8)
    for k, lab in (("power_hp", "total"), ("power_mr_hp", "main rotor"), ("power_tr_hp", "tail rotor")):
        ax[1, 1].plot(x[ok], res.column(k)[ok], ".-", label=lab)
    ax[1, 1].set_ylabel("power required (hp)")
    ax[1, 1].legend(fontsize=8)
    for a in ax[1]:
        a.set_xlabel(xlabel)
    for a in ax.flat:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def bode_plot(lm, pairs, path, omega=None, title=""):
    """Bode plots (magnitude in dB of the state's unit per inch, phase in deg) of output/control pairs."""
    omega = np.logspace(-2, 2, 400) if omega is None else np.asarray(omega, dtype=float)
    fig = _figure((8, 6.5))
    (am, ap) = fig.subplots(2, 1, sharex=True)
    for out, ctl in pairs:
        h = frequency_response(lm, out, ctl, omega)
        unit = lm.state_units[lm.states.index(out)]
        am.semilogx(omega, 20 * np.log10(np.maximum(np.abs(h), 1e-300)), label=f"{out}/{ctl} ({unit} per in)")
        ap.semilogx(omega, np.degrees(np.unwrap(np.angle(h))), label=f"{out}/{ctl}")
    am.set_ylabel("magnitude (dB)")
    ap.set_ylabel("phase (deg)")
    ap.set_xlabel("frequency (rad/s)")
    am.legend(fontsize=8)
    for a in (am, ap):
        a.grid(alpha=0.3, which="both")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def plot_comparison(history, linear: dict | None, path, title=""):
    """Nonlinear time history with the linear overlay: rates, attitudes, velocities, controls."""
    t = history.t
    fig = _figure((10, 7))
    ax = fig.subplots(2, 2, sharex=True)
    panels = (
        (ax[0, 0], ("q", "p", "r"), "rate (deg/s)", DEG_PER_RAD, False),
        (ax[1, 0], ("u", "v", "w"), "velocity change from t = 0 (ft/s)", 1.0, True),
    )
    for a, items, lab, f, rel in panels:
        for name in items:
            ref = history[name][0] if rel else 0.0
            (line,) = a.plot(t, (history[name] - ref) * f, label=f"{name} nonlinear")
            if linear is not None and name in linear:
                a.plot(t, (linear[name] - ref) * f, "--", color=line.get_color(), label=f"{name} linear")
        a.set_ylabel(lab)
        a.legend(fontsize=7, ncol=2)
    a = ax[0, 1]
    for col, name in (("theta_deg", "theta"), ("phi_deg", "phi")):
        (line,) = a.plot(t, history[col], label=f"{name} nonlinear")
        if linear is not None and name in linear:
            a.plot(t, linear[name] * DEG_PER_RAD, "--", color=line.get_color(), label=f"{name} linear")
    a.set_ylabel("attitude (deg)")
    a.legend(fontsize=7, ncol=2)
    a = ax[1, 1]
    for c in CONTROL_NAMES[:4]:
        a.plot(t, history[f"u_{c}"], label=c)
    a.set_ylabel("control (in)")
    a.legend(fontsize=7, ncol=2)
    for a in ax[1]:
        a.set_xlabel("time (s)")
    for a in ax.flat:
        a.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    return path


def plot_root_locus(sw_speeds, eig_lists, path):
    """App. I eigenvalues at each airspeed on one complex plane, coloured by airspeed (kt); writes a PNG."""
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    fig = _figure((8, 6))
    ax = fig.subplots()
    cmap = colormaps["viridis"]
    vmax = max(sw_speeds) if sw_speeds else 1.0
    for v, ev in zip(sw_speeds, eig_lists, strict=False):
        ax.scatter(np.real(ev), np.imag(ev), s=12, color=cmap(v / vmax if vmax else 0.0))
    sm = ScalarMappable(cmap=cmap, norm=Normalize(0, vmax))
    fig.colorbar(sm, ax=ax, label="airspeed (kt)")
    ax.axvline(0, color="k", lw=0.8)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("real part (1/s)")
    ax.set_ylabel("imaginary part (rad/s)")
    ax.set_title("App. I 6-DOF model: eigenvalues against airspeed")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def plot_replay(t, x, path):
    """Altitude, body velocities and rates of a re-simulated recording (states ``x`` at times ``t``)."""
    from helidyn.model.state import index

    fig = _figure((9, 8))
    ax = fig.subplots(3, 1, sharex=True)
    ax[0].plot(t, -x[:, index("z_d")], label="altitude (ft)")
    for n in ("u", "v", "w"):
        ax[1].plot(t, x[:, index(n)], label=f"{n} (ft/s)")
    for n in ("p", "q", "r"):
        ax[2].plot(t, np.degrees(x[:, index(n)]), label=f"{n} (deg/s)")
    for a in ax:
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    ax[-1].set_xlabel("time (s)")
    fig.savefig(path, dpi=100)
    return path
