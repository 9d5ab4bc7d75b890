"""Every figure of studies: trim envelopes, eigenvalues, Monte Carlo histograms.

Figures are drawn on :class:`matplotlib.figure.Figure` (Agg canvas when saved), never through
pyplot, so the caller's matplotlib backend is left alone.
"""

from __future__ import annotations

import math

import numpy as np

from helidyn.study.catalogue import _input_column
from helidyn.study.stats import _columns_np, _varied, mean_confidence_interval


def _envelope_plot(sub, g, sdir, catalogue):
    from matplotlib.figure import Figure

    grid_cols = [_input_column(v) for v in g["grid"]]
    numeric = [c for c in grid_cols if catalogue[c][1] in ("f8", "i8")]
    varied = _varied(sub, numeric)
    if not varied:
        return []
    x = "airspeed_kt" if "airspeed_kt" in varied else varied[0]
    series = [c for c in grid_cols if c != x and c in _varied(sub, grid_cols)]
    ys = [c for c in ("power_hp", "col_pct", "lon_pct", "theta_deg") if c in sub.column_names]
    if "modes_max_real" in sub.column_names:
        ys = ys[:3] + ["modes_max_real"]
    present = [c for c in ys if any(v is not None for v in sub.column(c).to_pylist())]
    if not present:
        return []
    data = _columns_np(sub, [x] + series + present + ["success", "trim_success"])
    ok = [bool(a) for a in data["trim_success"]]
    keys = sorted(
        {tuple(data[s][i] for s in series) for i in range(sub.num_rows)}, key=lambda k: tuple((v is None, v) for v in k)
    )
    nrow = 2 if len(present) > 2 else 1
    ncol = 2 if len(present) > 1 else 1
    fig = Figure(figsize=(5.2 * ncol, 3.8 * nrow))
    axes = fig.subplots(nrow, ncol, squeeze=False)
    for ax, y in zip(axes.flat, present, strict=False):
        for key in keys:
            pts = {}
            for i in range(sub.num_rows):
                if tuple(data[s][i] for s in series) != key or not ok[i] or data[y][i] is None:
                    continue
                pts.setdefault(data[x][i], []).append(data[y][i])
            if not pts:
                continue
            xs = sorted(pts)
            label = ", ".join(
                f"{s} = {v:g}" if isinstance(v, float) else f"{s} = {v}" for s, v in zip(series, key, strict=False)
            )
            ax.plot(xs, [float(np.mean(pts[v])) for v in xs], ".-", label=label or None)
        fails = [data[x][i] for i in range(sub.num_rows) if not ok[i]]
        if y == "power_hp":
            ax.axhline(g["power_available_hp"], color="k", ls="--", lw=0.8, label="power available")
        if y == "modes_max_real":
            ax.axhline(0.0, color="k", lw=0.8)
        unit = catalogue[y][2]
        ax.set_ylabel(f"{y} ({unit})" if unit else y)
        ax.set_xlabel(f"{x} ({catalogue[x][2]})" if catalogue[x][2] else x)
        if fails:
            ax.plot(fails, [ax.get_ylim()[0]] * len(fails), "rx", ms=6, label="no trim")
        ax.grid(alpha=0.3)
        if keys and any(keys) or fails or y == "power_hp":
            ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(present) :]:
        ax.set_visible(False)
    fig.suptitle(f"{g['name']}: trim envelope" + (f" — {g['description']}" if g["description"] else ""), fontsize=10)
    fig.tight_layout()
    path = sdir / f"envelope_{g['name']}.png"
    fig.savefig(path, dpi=100)
    files = [str(path)]
    if "mode_real" in sub.column_names:
        files += _modes_plot(sub, g, sdir, x, catalogue)
    return files


def _modes_plot(sub, g, sdir, x, catalogue):
    from matplotlib.figure import Figure

    names, re_, im, xv = (sub.column(c).to_pylist() for c in ("mode_name", "mode_real", "mode_imag", x))
    pts = [
        (r, i, xx)
        for ns, rs, is_, xx in zip(names, re_, im, xv, strict=False)
        if ns
        for n, r, i in zip(ns, rs, is_, strict=False)
        if "flapping" not in n and "rotor" not in n and "SCAS" not in n
    ]
    if not pts:
        return []
    fig = Figure(figsize=(6.5, 4.5))
    ax = fig.subplots()
    sc = ax.scatter([p[0] for p in pts], [p[1] for p in pts], c=[p[2] for p in pts], cmap="viridis", s=14)
    fig.colorbar(sc, ax=ax, label=f"{x} ({catalogue[x][2]})" if catalogue[x][2] else x)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("real part (1/s)")
    ax.set_ylabel("imaginary part (rad/s)")
    ax.set_title(f"{g['name']}: rigid-body eigenvalues", fontsize=10)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = sdir / f"modes_{g['name']}.png"
    fig.savefig(path, dpi=100)
    return [str(path)]


def _montecarlo_plot(sub, g, sdir, outs, data, confidence):
    """Histograms of the main outputs of a Monte Carlo group (from :func:`_montecarlo_statistics`);
    the file written, or None when there is nothing to draw."""
    from matplotlib.figure import Figure

    main = [
        o for o in outs if o.startswith("sim_") and (o.endswith("_max") or o.endswith("_min") or o.endswith("_std"))
    ]
    main = (main or [o for o in outs if o in ("power_hp", "col_pct", "theta_deg")])[:6]
    if not main:
        return None
    ncol = min(3, len(main))
    nrow = math.ceil(len(main) / ncol)
    fig = Figure(figsize=(4.3 * ncol, 3.3 * nrow))
    axes = fig.subplots(nrow, ncol, squeeze=False)
    for ax, o in zip(axes.flat, main, strict=False):
        for gi in sorted(set(data["grid_index"])):
            vals = [
                data[o][i]
                for i in range(sub.num_rows)
                if data["grid_index"][i] == gi and data["success"][i] and data[o][i] is not None
            ]
            if not vals:
                continue
            s = mean_confidence_interval(vals, confidence)
            line = ax.axvline(s["mean"], lw=1.2)
            ax.hist(vals, bins=min(20, max(3, len(vals) // 2)), alpha=0.45, color=line.get_color())
            if math.isfinite(s["ci_low"]):
                ax.axvspan(s["ci_low"], s["ci_high"], color=line.get_color(), alpha=0.15)
        ax.set_xlabel(o, fontsize=8)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(main) :]:
        ax.set_visible(False)
    fig.suptitle(
        f"{g['name']}: Monte Carlo, {g['random']['n']} samples per point (line: mean, band: "
        f"{confidence:.0%} CI of the mean)",
        fontsize=9,
    )
    fig.tight_layout()
    path = sdir / f"montecarlo_{g['name']}.png"
    fig.savefig(path, dpi=100)
    return str(path)
