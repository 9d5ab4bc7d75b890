"""Every figure helidyn draws: trim sweeps, Bode plots, nonlinear runs with the linear overlay.

Drawn on :class:`matplotlib.figure.Figure` objects with the Agg canvas, never through pyplot's global
state, so the caller's backend (a notebook's, a GUI's) is left alone and no window opens.  Each
function writes one PNG and returns its path.  Legends sit beside the axes, never over the traces.

matplotlib is the ``plot`` extra (``pip install 'helidyn[plot]'``), not a core dependency: without it
every function here raises an ImportError whose message says so (:data:`PLOT_EXTRA`), and
:func:`have_matplotlib` lets a caller skip a figure instead.
"""

from __future__ import annotations

import numpy as np

from helidyn.analysis.linearize import frequency_response
from helidyn.model.indices import CONTROL_NAMES
from helidyn.units import DEG_PER_RAD

#: the one-line message when matplotlib is missing
PLOT_EXTRA = "plotting needs matplotlib: pip install 'helidyn[plot]'"


def have_matplotlib() -> bool:
    """True when matplotlib can be imported (the ``plot`` extra is installed)."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def require_matplotlib() -> None:
    """Raise ``ImportError(PLOT_EXTRA)`` when matplotlib is missing (before any long work that plots)."""
    if not have_matplotlib():
        raise ImportError(PLOT_EXTRA)


def _figure(figsize):
    require_matplotlib()
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def _legend(ax, **kw):
    """The legend beside the axes (right), never over the traces."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=kw.pop("fontsize", 8), **kw)


def plot_sweep(res, path, xcol="airspeed_kt", xlabel="airspeed (kt)", power_available=None):
    """Controls (% travel), attitudes, flapping and power against the swept variable, one PNG.

    ``power_available`` (hp): drawn as a line on the power panel.  The flapping panel shows the
    hub-wind angles (a1, b1) solid with dots and the hub-body ones (a1s, b1s) dashed with crosses, in
    one colour per pair: in straight flight without sideslip the two frames coincide and the lines
    lie on each other, which the two styles keep visible.
    """
    ok = np.array([r["success"] for r in res.rows], dtype=bool)
    x = res.column(xcol)
    fig = _figure((12, 7.5))
    ax = fig.subplots(2, 2, sharex=True)
    for k, lab in (
        ("lon_pct", "long. cyclic"),
        ("col_pct", "collective"),
        ("lat_pct", "lat. cyclic"),
        ("ped_pct", "pedals"),
    ):
        ax[0, 0].plot(x[ok], res.column(k)[ok], ".-", label=lab)
    ax[0, 0].set_ylabel("control position (% of travel)")
    for k, lab in (("theta_deg", "pitch theta"), ("phi_deg", "roll phi")):
        ax[0, 1].plot(x[ok], res.column(k)[ok], ".-", label=lab)
    ax[0, 1].set_ylabel("attitude (deg)")
    for k, lab, style, colour in (
        ("a1_deg", "a1 hub-wind (aft)", dict(ls="-", marker="o", ms=4, lw=2.2), "C0"),
        ("a1s_deg", "a1s hub-body", dict(ls="--", marker="x", ms=6, lw=1.2), "C0"),
        ("b1_deg", "b1 hub-wind", dict(ls="-", marker="o", ms=4, lw=2.2), "C1"),
        ("b1s_deg", "b1s hub-body", dict(ls="--", marker="x", ms=6, lw=1.2), "C1"),
    ):
        ax[1, 0].plot(x[ok], res.column(k)[ok], color=colour, label=lab, **style)
    ax[1, 0].set_ylabel("flapping (deg)")
    for k, lab in (("power_hp", "total"), ("power_mr_hp", "main rotor"), ("power_tr_hp", "tail rotor")):
        ax[1, 1].plot(x[ok], res.column(k)[ok], ".-", label=lab)
    if power_available is not None:
        ax[1, 1].axhline(power_available, color="k", ls=":", lw=1.5, label=f"available ({power_available:.0f} hp)")
    ax[1, 1].set_ylabel("power (hp)")
    for a in ax.flat:
        _legend(a)
        a.grid(alpha=0.3)
    for a in ax[1]:
        a.set_xlabel(xlabel)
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
    _legend(am)
    for a in (am, ap):
        a.grid(alpha=0.3, which="both")
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=110)
    return path


def plot_comparison(history, linear: dict | None, path, title=""):
    """Nonlinear time history with the linear overlay: rates, attitudes, velocities, controls."""
    t = history.t
    fig = _figure((12, 7))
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
        _legend(a, fontsize=7)
    a = ax[0, 1]
    for col, name in (("theta_deg", "theta"), ("phi_deg", "phi")):
        (line,) = a.plot(t, history[col], label=f"{name} nonlinear")
        if linear is not None and name in linear:
            a.plot(t, linear[name] * DEG_PER_RAD, "--", color=line.get_color(), label=f"{name} linear")
    a.set_ylabel("attitude (deg)")
    _legend(a, fontsize=7)
    a = ax[1, 1]
    for c in CONTROL_NAMES[:4]:
        a.plot(t, history[f"u_{c}"], label=c)
    a.set_ylabel("control (in)")
    _legend(a, fontsize=7)
    for a in ax[1]:
        a.set_xlabel("time (s)")
    for a in ax.flat:
        a.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=100)
    return path


def _mode_label(name: str) -> str:
    return name.split(" (")[0]  # "phugoid (coupled with r)" -> "phugoid"


def plot_root_locus(sw_speeds, eig_lists, path, mode_lists=None, zoom_radius=1.0):
    """App. I eigenvalues at each airspeed, coloured by airspeed (kt); writes a PNG.

    Left: every eigenvalue (upper half plane; the lower half is its mirror image).  Right: the
    region within ``zoom_radius`` (1/s) of the origin, where the slow modes (phugoid, spiral, the
    hover oscillations) lie on top of each other in the full view.  ``mode_lists`` (one list of
    :class:`~helidyn.analysis.modes.Mode` per speed, as ``eig_lists``) labels each mode by name at
    the lowest and the highest speed (a circle marks the lowest speed's end of a branch, a square
    the highest's), in the zoom when it lies there, else in the full view.
    """
    require_matplotlib()
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    fig = _figure((13, 6))
    full, zoom = fig.subplots(1, 2)
    cmap = colormaps["viridis"]
    vmax = max(sw_speeds) if len(sw_speeds) else 1.0
    for v, ev in zip(sw_speeds, eig_lists, strict=False):
        ev = np.asarray(ev)
        ev = ev[ev.imag >= -1e-9]
        for ax in (full, zoom):
            ax.scatter(ev.real, ev.imag, s=12, color=cmap(v / vmax if vmax else 0.0), zorder=2)
    fig.colorbar(ScalarMappable(cmap=cmap, norm=Normalize(0, vmax)), ax=[full, zoom], label="airspeed (kt)")
    r = zoom_radius
    zoom.set_xlim(-r, 0.4 * r)
    zoom.set_ylim(-0.05 * r, r)
    full.add_patch(_zoom_box(-r, -0.05 * r, 1.4 * r, 1.05 * r))
    if mode_lists:
        ends = [(0, "o")] + ([(len(mode_lists) - 1, "s")] if len(mode_lists) > 1 else [])
        for i, marker in ends:
            kt = sw_speeds[i]
            for m in mode_lists[i]:
                lam = m.eigenvalue
                if lam.imag < -1e-9:
                    continue
                text = f"{_mode_label(m.name)} ({kt:.0f} kt)"
                in_zoom = -r <= lam.real <= 0.4 * r and lam.imag <= r
                ax = zoom if in_zoom else full  # each label once, where it can be read
                ax.scatter([lam.real], [lam.imag], s=50, facecolors="none", edgecolors="k", marker=marker, zorder=3)
                real_root = abs(lam.imag) < 0.02 * (r if in_zoom else max(1.0, full.get_ylim()[1]))
                ax.annotate(
                    text,
                    (lam.real, lam.imag),
                    xytext=(3, 6) if real_root else (4, 4),
                    textcoords="offset points",
                    fontsize=7,
                    rotation=50 if real_root else 0,  # real roots crowd the axis: labels slant up
                    rotation_mode="anchor",
                )
    for ax, title in ((full, "all eigenvalues"), (zoom, f"near the origin (|real|, imag < {r:g})")):
        ax.axvline(0, color="k", lw=0.8)
        ax.axhline(0, color="k", lw=0.8)
        ax.set_xlabel("real part (1/s)")
        ax.set_ylabel("imaginary part (rad/s)")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
    fig.suptitle("App. I 6-DOF model: eigenvalues against airspeed (upper half plane)")
    fig.savefig(path, dpi=110)
    return path


def _zoom_box(x, y, w, h):
    from matplotlib.patches import Rectangle

    return Rectangle((x, y), w, h, fill=False, ls="--", lw=0.8, color="grey")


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
        _legend(a)
        a.grid(alpha=0.3)
    ax[-1].set_xlabel("time (s)")
    fig.savefig(path, dpi=100)
    return path
