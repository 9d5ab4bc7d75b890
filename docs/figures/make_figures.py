"""Draw the convention diagrams of the documentation (PNG files beside this script).

Run from anywhere with the project's environment::

    python docs/figures/make_figures.py

Writes body_axes.png, rotor_azimuth.png and stations.png.  The drawings are
schematic (not to scale) except stations.png, which plots the component
locations of the built-in configuration files.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Arc, Circle, Ellipse, FancyArrowPatch, Polygon  # noqa: E402

HERE = Path(__file__).resolve().parent
AXIS = "#c0392b"  # body axes
REF = "#2c6fbb"  # reference axes (STA, BL, WL)
ROT = "#1e8449"  # rotation arrows
GREY = "#7f8c8d"
SAVE = dict(dpi=110, bbox_inches="tight", metadata={"Software": None})


def arrow(ax, x0, y0, x1, y1, color, text="", dx=0.0, dy=0.0, lw=2.0, fs=11, ha="center"):
    ax.add_patch(FancyArrowPatch((x0, y0), (x1, y1), arrowstyle="-|>", mutation_scale=16, lw=lw, color=color))
    if text:
        ax.text(x1 + dx, y1 + dy, text, color=color, fontsize=fs, ha=ha, va="center")


def curved(ax, center, radius, theta1, theta2, color, text, tpos, clockwise=False):
    """Arc with an arrow head at theta2 (degrees, counter-clockwise on the page)."""
    ax.add_patch(
        Arc(center, 2 * radius, 2 * radius, theta1=min(theta1, theta2), theta2=max(theta1, theta2), color=color, lw=1.8)
    )
    t = math.radians(theta2)
    ex, ey = center[0] + radius * math.cos(t), center[1] + radius * math.sin(t)
    sgn = -1.0 if clockwise else 1.0
    tx, ty = -math.sin(t) * sgn, math.cos(t) * sgn  # tangent in the direction of travel
    ax.add_patch(
        FancyArrowPatch(
            (ex - 0.01 * tx, ey - 0.01 * ty),
            (ex + 0.06 * tx, ey + 0.06 * ty),
            arrowstyle="-|>",
            mutation_scale=14,
            color=color,
            lw=1.5,
        )
    )
    ax.text(*tpos, text, color=color, fontsize=11, ha="center", va="center")


def _fuselage_side(ax):
    """Schematic helicopter seen from the right side, nose to the right (not to scale)."""
    ax.add_patch(Ellipse((0.35, 0.0), 1.7, 0.75, fc="#ecf0f1", ec="k", lw=1.2))
    ax.add_patch(
        Polygon([(-0.4, 0.12), (-2.2, 0.18), (-2.2, 0.05), (-0.45, -0.12)], closed=True, fc="#ecf0f1", ec="k", lw=1.2)
    )
    ax.add_patch(
        Polygon([(-2.2, 0.05), (-2.05, 0.6), (-1.85, 0.6), (-1.95, 0.12)], closed=True, fc="#ecf0f1", ec="k", lw=1.0)
    )
    ax.add_patch(Circle((-2.15, 0.42), 0.22, fc="none", ec=GREY, lw=1.2, ls="--"))
    ax.plot([0.3, 0.3], [0.37, 0.62], color="k", lw=2)
    ax.plot([-1.4, 2.0], [0.64, 0.64], color="k", lw=2.5)
    ax.plot([-0.3, 0.9], [-0.52, -0.52], color="k", lw=2)
    ax.plot([-0.1, -0.05], [-0.52, -0.33], color="k", lw=1)
    ax.plot([0.7, 0.65], [-0.52, -0.33], color="k", lw=1)


def body_axes():
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 5.2))
    # ---- side view from the right: nose right, x right, z down, y toward the viewer
    _fuselage_side(a1)
    cg = (0.3, 0.0)
    a1.plot(*cg, marker="o", ms=9, mfc="w", mec="k", mew=2, zorder=5)
    a1.text(cg[0] + 0.07, cg[1] + 0.1, "c.g.", fontsize=10)
    arrow(a1, *cg, 1.55, 0.0, AXIS, "x (forward)", dx=0.05, ha="left")
    arrow(a1, *cg, 0.3, -1.05, AXIS, "z (down)", dy=-0.1)
    a1.plot(*cg, marker="o", ms=4, color=AXIS, zorder=6)
    a1.text(0.44, -0.22, "y toward you (right)", color=AXIS, fontsize=9)
    curved(a1, cg, 0.55, -40, 35, ROT, "q > 0\nnose up", (1.25, 0.42))
    # reference axes: origin ahead of and below the aircraft
    o = (2.15, -0.95)
    arrow(a1, *o, 1.45, -0.95, REF, "STA (aft)", dy=-0.13)
    arrow(a1, *o, 2.15, -0.25, REF, "WL (up)", dx=0.05, ha="left")
    a1.text(o[0] + 0.05, o[1] - 0.12, "reference\norigin", color=REF, fontsize=8, va="top")
    a1.set_title("Side view (from the right): body axes x, z and stations/waterlines")
    a1.set_xlim(-2.6, 2.8)
    a1.set_ylim(-1.35, 1.0)
    # ---- top view: x up the page (forward), y right, z into the page
    a2.add_patch(Ellipse((0.0, 0.35), 0.75, 1.7, fc="#ecf0f1", ec="k", lw=1.2))
    a2.add_patch(
        Polygon([(-0.1, -0.45), (-0.05, -2.2), (0.05, -2.2), (0.1, -0.45)], closed=True, fc="#ecf0f1", ec="k", lw=1.0)
    )
    a2.plot([-0.35, -0.05], [-2.1, -2.1], color=GREY, lw=3)
    a2.add_patch(Circle((0.0, 0.3), 1.45, fc="none", ec=GREY, lw=1.0, ls="--"))
    cg = (0.0, 0.3)
    a2.plot(*cg, marker="o", ms=11, mfc="w", mec=AXIS, mew=1.5, zorder=5)
    a2.plot(*cg, marker="x", ms=7, color=AXIS, mew=1.5, zorder=6)
    a2.text(cg[0] + 0.1, cg[1] - 0.22, "z into the\npage (down)", color=AXIS, fontsize=9, va="top")
    arrow(a2, *cg, 0.0, 1.55, AXIS, "x (forward)", dy=0.12)
    arrow(a2, *cg, 1.25, 0.3, AXIS, "y (right)", dx=0.05, ha="left")
    curved(a2, cg, 0.55, 150, 60, ROT, "r > 0\nnose right", (-0.75, 1.1), clockwise=True)
    curved(a2, cg, 1.45, 250, 300, ROT, "main rotor: counter-clockwise\nseen from above (AH-1G)", (0.95, -1.55))
    arrow(a2, -1.6, -2.3, -0.9, -2.3, REF, "BL (right)", dx=0.05, ha="left")
    a2.text(-1.62, -2.45, "roll p > 0: right side down", color=ROT, fontsize=10, va="top")
    a2.set_title("Top view: body axes x, y; yaw rate r")
    a2.set_xlim(-2.1, 2.1)
    a2.set_ylim(-2.75, 1.85)
    for a in (a1, a2):
        a.set_aspect("equal")
        a.axis("off")
    fig.tight_layout()
    fig.savefig(HERE / "body_axes.png", **SAVE)
    plt.close(fig)


def rotor_azimuth():
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 5.4))
    # ---- disk from above in hub-wind axes: x_W along the in-plane air-relative hub velocity
    a1.add_patch(Circle((0, 0), 1.0, fc="#fbfcfc", ec="k", lw=1.2))
    arrow(a1, 0, 0, 0, 1.45, AXIS, "x_W: in-plane hub velocity\nrelative to the air", dy=0.22)
    arrow(a1, 0, 0, 1.3, 0, AXIS, "y_W", dy=0.14)
    for k in range(3):
        y = 1.75 - 0.18 * k
        arrow(a1, -1.55 + 0.12 * k, y - 0.05, -1.55 + 0.12 * k, y - 0.45, GREY, lw=1.2)
    a1.text(-1.45, 1.9, "relative wind", color=GREY, fontsize=9, ha="center")
    for psi, lab, pos in (
        (0, "ψ = 0\ndownwind", (0.0, -1.22)),
        (90, "ψ = 90°\nadvancing", (1.3, -0.25)),
        (180, "ψ = 180°\nupwind", (-0.45, 1.15)),
        (270, "ψ = 270°\nretreating", (-1.3, 0.0)),
    ):
        # psi from downwind (-x_W) counter-clockwise seen from above: x = -cos psi, y = sin psi
        px, py = math.sin(math.radians(psi)), -math.cos(math.radians(psi))
        a1.plot([0, px], [0, py], color=GREY, lw=0.8, ls=":")
        a1.text(*pos, lab, fontsize=9, ha="center", va="center")
    psi = 125.0
    bx, by = math.sin(math.radians(psi)), -math.cos(math.radians(psi))
    a1.plot([0, bx], [0, by], color="k", lw=4, solid_capstyle="round")
    a1.text(0.5 * bx - 0.05, 0.5 * by + 0.12, "blade at ψ", fontsize=9, ha="right")
    curved(a1, (0, 0), 0.45, 285, 345, ROT, "ψ increases with\nrotation (ccw)", (0.2, -0.6))
    a1.text(
        0,
        -1.6,
        "β(ψ) = a0 − a1 cos ψ − b1 sin ψ\n"
        "a1 > 0: disk tilts aft (low at ψ = 0)    b1 > 0: disk tilts toward ψ = 90° (low there)",
        ha="center",
        fontsize=9.5,
    )
    a1.set_title("Rotor disk from above (hub-wind axes, counter-clockwise rotor)")
    a1.set_xlim(-2.0, 2.0)
    a1.set_ylim(-1.95, 2.05)
    # ---- side view: shaft, hub-body axes, tip-path plane tilted aft by a1, thrust along the shaft
    tilt = math.radians(12)
    a2.plot([0, 0], [-1.0, 0], color="k", lw=3)
    a2.plot(0, 0, marker="o", ms=7, color="k")
    arrow(a2, 0, 0, 0, -0.85, AXIS, "z_H (down the shaft)", dx=0.06, dy=-0.05, ha="left")
    arrow(a2, 0, 0, 1.25, 0, AXIS, "x_H (forward)", dx=0.05, ha="left")
    a2.plot([-1.2, 1.2], [0, 0], color=GREY, lw=1, ls="--")
    a2.text(-1.2, -0.09, "hub plane", color=GREY, fontsize=9)
    tx, ty = math.cos(tilt), math.sin(tilt)
    a2.plot([-1.2 * tx, 1.2 * tx], [-1.2 * ty + 0.25, 1.2 * ty + 0.25], color="k", lw=3)
    a2.text(1.2 * tx + 0.05, 1.2 * ty + 0.3, "tip-path plane\n(a1 > 0: aft tilt)", fontsize=9)
    arrow(a2, 0, 0.25, -0.9 * ty, 0.25 + 0.9 * tx, ROT, "T (up, normal to the\ntip-path plane)", dy=0.12)
    a2.add_patch(Arc((0, 0.25), 1.2, 1.2, theta1=90, theta2=90 + math.degrees(tilt), color=ROT, lw=1.2))
    a2.text(-0.36, 0.95, "a1", color=ROT, fontsize=10)
    a2.text(
        0,
        -1.25,
        "aft cyclic stick → B1s < 0 → a1 > 0 → nose-up moment\nright stick → A1s > 0 → b1 > 0 → right roll",
        ha="center",
        fontsize=9.5,
    )
    a2.set_title("Side view (nose right): flapping and thrust")
    a2.set_xlim(-1.7, 2.1)
    a2.set_ylim(-1.45, 1.45)
    for a in (a1, a2):
        a.set_aspect("equal")
        a.axis("off")
    fig.tight_layout()
    fig.savefig(HERE / "rotor_azimuth.png", **SAVE)
    plt.close(fig)


def stations():
    """Component locations (STA, WL) of the built-in configuration files, relative to each c.g."""
    from helidyn.config.loader import load_aircraft

    data = HERE.parent.parent / "src" / "helidyn" / "aircraft" / "data"
    fig, axes = plt.subplots(2, 1, figsize=(12, 7.5))
    for ax, fname in zip(axes, ("ah1g.toml", "bo105.toml"), strict=False):
        ac = load_aircraft(data / fname)
        m = ac.mass
        pts = {
            "c.g.": (m.cg_station, m.cg_waterline),
            "MR hub": (ac.main_rotor.hub_station, ac.main_rotor.hub_waterline),
            "TR hub": (ac.tail_rotor.hub_station, ac.tail_rotor.hub_waterline),
            "HS": (ac.horizontal_stabilizer.station, ac.horizontal_stabilizer.waterline),
            "VF": (ac.vertical_fin.station, ac.vertical_fin.waterline),
            "fuselage ref.": (ac.fuselage.ref_station, ac.fuselage.ref_waterline),
        }
        r_in = 12.0 * ac.main_rotor.radius
        hs, hw = pts["MR hub"]
        tilt = ac.main_rotor.shaft_tilt
        ax.plot(
            [hs - r_in * math.cos(tilt), hs + r_in * math.cos(tilt)],
            [hw - r_in * math.sin(tilt), hw + r_in * math.sin(tilt)],
            color=GREY,
            lw=2,
            alpha=0.6,
        )
        rt = 12.0 * ac.tail_rotor.radius
        ax.add_patch(Circle(pts["TR hub"], rt, fc="none", ec=GREY, lw=1.5, alpha=0.6))
        markers = ("o", "s", "D", "^", "v", "x")
        for k, (name, (s, w)) in enumerate(pts.items()):
            ax.plot(
                s,
                w,
                markers[k],
                ms=12 if k == 0 else 8,
                color=f"C{k}",
                mfc="none" if k == 0 else f"C{k}",
                mew=2,
                label=f"{name}: STA {s:g}, WL {w:g}",
            )
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        lo, hi = ax.get_xlim()
        ax.set_xlim(hi + 20, lo - 20)  # STA positive aft: nose to the right
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set_xlabel("station STA (in, positive aft)")
        ax.set_ylabel("waterline WL (in)")
        ax.set_title(f"{ac.name} ({fname}): component locations; main rotor edge-on, tail rotor face-on (grey)")
    fig.tight_layout()
    fig.savefig(HERE / "stations.png", **SAVE)
    plt.close(fig)


def main():
    body_axes()
    rotor_azimuth()
    stations()
    for name in ("body_axes.png", "rotor_azimuth.png", "stations.png"):
        print(HERE / name)


if __name__ == "__main__":
    main()
