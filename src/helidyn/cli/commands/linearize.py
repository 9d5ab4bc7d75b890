"""``helidyn linearize``: the linear model (App. I 6-DOF, or the full-order one), optionally Bode plots."""

from __future__ import annotations

from pathlib import Path

from helidyn.cli.common import (
    CliError,
    add_common_options,
    add_condition_options,
    emit,
    linear_model,
    output_dir,
    status,
    write_output,
)

EPILOG = """examples:
  helidyn linearize --speed 60kt
  helidyn linearize --speed 100kt --full --format json
  helidyn linearize --speed 100kt --output out/lin            (linear_model.csv and .mat)
  helidyn linearize --speed 60kt --bode q/lon,p/lat --output out/lin
"""


def add_parser(subparsers):
    p = subparsers.add_parser(
        "linearize",
        help="linear model (App. I 6-DOF, or --full)",
        description="The linear model xdot = F x + G u about a trim: the 6-DOF model of App. I, or the "
        "full-order one; its stability and control derivatives.",
        epilog=EPILOG,
    )
    add_common_options(p)
    add_condition_options(p)
    p.add_argument("--full", action="store_true", help="full-order model (flapping, rotor speed, governor)")
    p.add_argument(
        "--bode", metavar="OUT/CTL,...", help="Bode plot of output/control pairs, e.g. q/lon,p/lat (bode.png)"
    )
    p.set_defaults(func=run)
    return p


def interpreted(args) -> bool:
    """A trim and difference Jacobians, a few hundred model evaluations: faster in plain Python than loading numba."""
    return True


def ahead_of_time(args) -> bool:
    """A trim and difference Jacobians: the derivative only, an entry point of the ahead-of-time module."""
    return True


def unit_suffix(unit: str) -> str:
    """A unit as the end of a column name: ``ft/s`` -> ``ft_s``, ``%`` -> ``pct``, ``-`` -> nothing."""
    return {"-": "", "": "", "%": "pct", "% travel": "pct"}.get(unit, unit.replace("/", "_").replace(" ", ""))


def column_name(name: str, unit: str) -> str:
    suffix = unit_suffix(unit)
    return f"{name}_{suffix}" if suffix else name


def rows(lm) -> list:
    """The CSV rows of ``[F G]``, header first: a row per state (its name and unit), a column per
    state and control named with its unit (``u_ft_s``, ``lon_in``); the entry in row i, column j is
    d(dx_i/dt)/dx_j, in (unit of row i)/s per unit of column j."""
    header = ["state", "state_unit"]
    header += [column_name(s, u) for s, u in zip(lm.states, lm.state_units, strict=True)]
    header += [column_name(c, u) for c, u in zip(lm.controls, lm.control_units, strict=True)]
    out = [header]
    for i, (s, u) in enumerate(zip(lm.states, lm.state_units, strict=True)):
        out.append([s, u] + [repr(float(v)) for v in lm.A[i]] + [repr(float(v)) for v in lm.B[i]])
    return out


def document(lm, res, d) -> dict:
    """The JSON document of a linear model (``--format json`` and ``linear_model.json``)."""
    from helidyn import __version__

    return {
        "helidyn_version": __version__,
        "kind": lm.kind,
        "condition": res.condition.describe(),
        "states": list(lm.states),
        "state_units": list(lm.state_units),
        "controls": list(lm.controls),
        "control_units": list(lm.control_units),
        "F": lm.A.tolist(),
        "G": lm.B.tolist(),
        "x0": lm.x0.tolist(),
        "u0": lm.u0.tolist(),
        "eigenvalues": [{"real": float(z.real), "imag": float(z.imag)} for z in lm.eigenvalues()],
        "derivatives": {k: {"value": v, "unit": u} for k, (v, u) in d.items()},
    }


def text(lm, res, d) -> list:
    import numpy as np

    with np.printoptions(precision=5, suppress=True, linewidth=160):
        lines = [
            f"linear model ({lm.kind}) at {res.condition.describe()}",
            "states: " + ", ".join(f"{s} [{u}]" for s, u in zip(lm.states, lm.state_units, strict=False)),
            "controls: " + ", ".join(f"{s} [{u}]" for s, u in zip(lm.controls, lm.control_units, strict=False)),
            "F =",
            str(lm.A),
            "G =",
            str(lm.B),
        ]
    lines.append("derivatives:")
    lines += [f"  {k:<8} {v:12.5g} {u}" for k, (v, u) in d.items()]
    return lines


def run(args) -> int:
    from helidyn.analysis.linearize import derivative_table

    out = output_dir(args)  # checked before the trim
    pairs = _bode_pairs(args.bode) if args.bode else None
    lm, res = linear_model(args)
    if pairs:
        _check_pairs(args.bode, pairs, lm)
    d = derivative_table(lm)
    emit(args, text(lm, res, d), rows(lm), document(lm, res, d))
    path = write_output(args, "linear_model", rows(lm), document(lm, res, d))
    if out is not None:
        from helidyn.io.matfile import save_linear_model

        save_linear_model(lm, out / "linear_model.mat")
        status(args, f"written: {path}, {out / 'linear_model.mat'}")
    if pairs:
        from helidyn.io.plots import bode_plot

        png = bode_plot(lm, pairs, (out or Path(".")) / "bode.png", title=res.condition.describe())
        status(args, f"plot: {png}")
    return 0


def _bode_pairs(spec):
    pairs = []
    for item in spec.split(","):
        if "/" not in item:
            raise CliError(f"--bode {spec!r}: write OUTPUT/CONTROL pairs, e.g. q/lon,p/lat")
        o, c = (s.strip() for s in item.split("/", 1))
        pairs.append((o, c))
    return pairs


def _check_pairs(spec, pairs, lm):
    for o, c in pairs:
        if o not in lm.states or c not in lm.controls:
            raise CliError(
                f"--bode pair {o + '/' + c!r}: outputs are {', '.join(lm.states)}; controls {', '.join(lm.controls)}"
            )
