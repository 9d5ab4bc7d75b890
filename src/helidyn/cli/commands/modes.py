"""``helidyn modes``: the eigenvalues of the linear model and the named modes."""

from __future__ import annotations

from helidyn.cli.common import add_common_options, add_condition_options, linear_model, output_dir, write_output

COLUMNS = ("name", "real", "imag", "wn_rad_s", "zeta", "period_s", "time_to_half_s", "time_to_double_s")


def add_parser(subparsers):
    p = subparsers.add_parser("modes", help="eigenvalues and named modes", epilog="example: helidyn modes --speed 60kt")
    add_common_options(p)
    add_condition_options(p)
    p.add_argument("--full", action="store_true", help="full-order model (flapping, rotor speed, governor)")
    p.set_defaults(func=run)
    return p


def interpreted(args) -> bool:
    """A trim and difference Jacobians, a few hundred model evaluations: faster in plain Python than loading numba."""
    return True


def run(args) -> int:
    from helidyn.analysis.modes import mode_table, modes

    output_dir(args)  # checked before the trim
    lm, res = linear_model(args)
    ms = modes(lm)
    if not args.quiet:
        print(f"modes ({lm.kind} model) at {res.condition.describe()}")
        print(mode_table(ms))
    rows = [list(COLUMNS)]
    for m in ms:
        d = m.as_dict()
        rows.append([d[k] for k in COLUMNS])
    write_output(args, "modes", rows, [m.as_dict() for m in ms])
    return 0
