"""``helidyn linearize``: the linear model (App. I 6-DOF, or the full-order one), optionally Bode plots."""

from __future__ import annotations

from pathlib import Path

from helidyn.cli.common import (
    CliError,
    add_common_options,
    add_condition_options,
    linear_model,
    output_dir,
    write_output,
)


def add_parser(subparsers):
    p = subparsers.add_parser(
        "linearize", help="linear model (App. I 6-DOF, or --full)", epilog="example: helidyn linearize --speed 60kt"
    )
    add_common_options(p)
    add_condition_options(p)
    p.add_argument("--full", action="store_true", help="full-order model (flapping, rotor speed, governor)")
    p.add_argument("--bode", metavar="OUT/CTL,...", help="Bode plot of output/control pairs, e.g. q/lon,p/lat")
    p.set_defaults(func=run)
    return p


def interpreted(args) -> bool:
    """A trim and difference Jacobians, a few hundred model evaluations: faster in plain Python than loading numba."""
    return True


def run(args) -> int:
    import numpy as np

    from helidyn.analysis.linearize import derivative_table

    out = output_dir(args)  # checked before the trim
    lm, res = linear_model(args)
    if not args.quiet:
        with np.printoptions(precision=5, suppress=True, linewidth=160):
            print(f"linear model ({lm.kind}) at {res.condition.describe()}")
            print("states: " + ", ".join(f"{s} [{u}]" for s, u in zip(lm.states, lm.state_units, strict=False)))
            print("controls: " + ", ".join(f"{s} [{u}]" for s, u in zip(lm.controls, lm.control_units, strict=False)))
            print("F =")
            print(lm.A)
            print("G =")
            print(lm.B)
    d = derivative_table(lm)
    if not args.quiet:
        print("derivatives:")
        for k, (v, u) in d.items():
            print(f"  {k:<8} {v:12.5g} {u}")
    rows = [["row"] + list(lm.states) + list(lm.controls)]
    for i, s in enumerate(lm.states):
        rows.append([s] + [repr(float(v)) for v in lm.A[i]] + [repr(float(v)) for v in lm.B[i]])
    path = write_output(
        args,
        "linear_model",
        rows,
        {
            "kind": lm.kind,
            "states": lm.states,
            "state_units": lm.state_units,
            "controls": lm.controls,
            "F": lm.A.tolist(),
            "G": lm.B.tolist(),
            "x0": lm.x0.tolist(),
            "u0": lm.u0.tolist(),
            "derivatives": {k: v for k, v in d.items()},
            "condition": res.condition.describe(),
        },
    )
    if out is not None:
        from helidyn.io.matfile import save_linear_model

        save_linear_model(lm, out / "linear_model.mat")
        if not args.quiet:
            print(f"written: {path}, {out / 'linear_model.mat'}")
    if args.bode:
        from helidyn.io.plots import bode_plot

        pairs = []
        for item in args.bode.split(","):
            if "/" not in item:
                raise CliError(f"--bode {args.bode!r}: write OUTPUT/CONTROL pairs, e.g. q/lon,p/lat")
            o, c = (s.strip() for s in item.split("/", 1))
            if o not in lm.states or c not in lm.controls:
                raise CliError(
                    f"--bode pair {item!r}: outputs are {', '.join(lm.states)}; controls {', '.join(lm.controls)}"
                )
            pairs.append((o, c))
        png = bode_plot(lm, pairs, (out or Path(".")) / "bode.png", title=res.condition.describe())
        if not args.quiet:
            print(f"plot: {png}")
    return 0
