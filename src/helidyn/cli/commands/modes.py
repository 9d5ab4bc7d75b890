"""``helidyn modes``: the eigenvalues of the linear model and the named modes."""

from __future__ import annotations

from helidyn.cli.common import (
    add_common_options,
    add_condition_options,
    emit,
    linear_model,
    output_dir,
    status,
    write_output,
)

EPILOG = """examples:
  helidyn modes --speed 60kt
  helidyn modes --speed 60kt --full
  helidyn modes --speed 100kt --format json | jq '.modes[] | select(.stable | not)'
  helidyn modes --speed 60kt --output out/modes             (modes.csv)
"""

#: the columns of modes.csv and ``--format csv``, each named with its unit: the eigenvalue's real part
#: (1/s) and imaginary part (rad/s), the natural frequency, damping ratio, period and the times to
#: half and to double amplitude ("inf" where there is none: a real root has no period)
COLUMNS = (
    "name",
    "real_1_s",
    "imag_rad_s",
    "wn_rad_s",
    "zeta",
    "period_s",
    "time_to_half_s",
    "time_to_double_s",
    "stable",
)


def add_parser(subparsers):
    p = subparsers.add_parser(
        "modes",
        help="eigenvalues and named modes",
        description="The eigenvalues of the linear model about a trim, each named from its eigenvector.",
        epilog=EPILOG,
    )
    add_common_options(p)
    add_condition_options(p)
    p.add_argument("--full", action="store_true", help="full-order model (flapping, rotor speed, governor)")
    p.set_defaults(func=run)
    return p


def interpreted(args) -> bool:
    """A trim and difference Jacobians, a few hundred model evaluations: faster in plain Python than loading numba."""
    return True


def ahead_of_time(args) -> bool:
    """A trim and difference Jacobians: the derivative only, an entry point of the ahead-of-time module."""
    return True


def record(m) -> dict:
    """A mode as ``{column: value}`` (:data:`COLUMNS`)."""
    return {
        "name": m.name,
        "real_1_s": float(m.eigenvalue.real),
        "imag_rad_s": float(m.eigenvalue.imag),
        "wn_rad_s": float(m.wn),
        "zeta": float(m.zeta),
        "period_s": float(m.period),
        "time_to_half_s": float(m.time_to_half),
        "time_to_double_s": float(m.time_to_double),
        "stable": bool(m.stable),
    }


def rows(ms) -> list:
    out = [list(COLUMNS)]
    for m in ms:
        r = record(m)
        out.append([repr(r[k]) if isinstance(r[k], float) else r[k] for k in COLUMNS])
    return out


def document(lm, res, ms) -> dict:
    """The JSON document: the modes (an infinite period or time, no oscillation or no halving, is null)
    with their eigenvector content by state."""
    from helidyn import __version__

    return {
        "helidyn_version": __version__,
        "kind": lm.kind,
        "condition": res.condition.describe(),
        "modes": [record(m) | {"content": {k: float(v) for k, v in m.content.items()}} for m in ms],
    }


def run(args) -> int:
    from helidyn.analysis.modes import mode_table, modes

    output_dir(args)  # checked before the trim
    lm, res = linear_model(args)
    ms = modes(lm)
    text = [f"modes ({lm.kind} model) at {res.condition.describe()}", mode_table(ms)]
    emit(args, text, rows(ms), document(lm, res, ms))
    path = write_output(args, "modes", rows(ms), document(lm, res, ms))
    if path:
        status(args, f"written: {path}")
    return 0
