"""``helidyn trim``: trim at one flight condition."""

from __future__ import annotations

from helidyn.cli.common import add_common_options, add_condition_options, output_dir, trim_from_args, write_output


def add_parser(subparsers):
    p = subparsers.add_parser(
        "trim", help="trim at one flight condition", epilog="example: helidyn trim --speed 60kt --climb 500fpm"
    )
    add_common_options(p)
    add_condition_options(p)
    p.set_defaults(func=run)
    return p


def interpreted(args) -> bool:
    """A trim, a few dozen model evaluations: faster in plain Python (10 ms) than loading numba (0.9 s)."""
    return True


def run(args) -> int:
    from helidyn.units import DEG_PER_RAD

    output_dir(args)  # checked before the trim
    res = trim_from_args(args)
    rows = [["quantity", "value", "unit"]]
    c = res.controls_in
    for k in ("lon", "col", "lat", "ped"):
        rows.append([f"control {k}", f"{c[k]:.4f}", "in"])
        rows.append([f"control {k}", f"{res.controls_percent[k]:.2f}", "% travel"])
    for k, v in res.blade_angles_deg.items():
        rows.append([k, f"{v:.4f}", "deg"])
    for k, v in res.attitude_deg.items():
        rows.append([k, f"{v:.4f}", "deg"])
    for k in ("a1s", "b1s", "a1", "b1"):
        rows.append([f"flapping {k}", f"{res.flapping_deg[k]:.4f}", "deg"])
    rows.append(["sideslip (track from heading)", f"{res.sideslip * DEG_PER_RAD:.4f}", "deg"])
    rows.append(["turn rate", f"{res.turn_rate * DEG_PER_RAD:.4f}", "deg/s"])
    for k, v in res.power_hp.items():
        rows.append([f"power {k}", f"{v:.2f}", "hp"])
    rows.append(["main-rotor torque", f"{res.torque_ftlb['main_rotor']:.1f}", "ft lb"])
    rows.append(["main-rotor thrust", f"{res.torque_ftlb['thrust_lb']:.1f}", "lb"])
    rows.append(["max residual / tolerance", f"{res.max_residual:.3g}", "-"])
    rows.append(["evaluations", str(res.nfev), "-"])
    if not args.quiet:
        print(f"trim: {res.condition.describe()}")
        for r in rows[1:]:
            print(f"  {r[0]:<32} {r[1]:>12} {r[2]}")
        for w in res.warnings:
            print(f"  warning: {w}")
    path = write_output(
        args,
        "trim",
        rows,
        {
            "condition": res.condition.describe(),
            "controls_in": res.controls_in,
            "controls_percent": res.controls_percent,
            "blade_angles_deg": res.blade_angles_deg,
            "attitude_deg": res.attitude_deg,
            "flapping_deg": res.flapping_deg,
            "power_hp": res.power_hp,
            "torque_ftlb": res.torque_ftlb,
            "residuals": res.residuals,
            "nfev": res.nfev,
        },
    )
    if path and not args.quiet:
        print(f"written: {path}")
    return 0
