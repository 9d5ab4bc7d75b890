"""``helidyn info``: the configuration summary with Table J-1 names."""

from __future__ import annotations

from helidyn.cli.common import add_common_options, aircraft, emit, output_dir, status, write_output

EPILOG = """examples:
  helidyn info
  helidyn info --aircraft bo105 --quiet
  helidyn info --set weight=8500 --format json
  helidyn info --format csv > parameters.csv
"""

#: the columns of info.csv and ``--format csv``: a row per parameter
COLUMNS = ("section", "key", "mnemonic", "symbol", "value", "unit", "name", "in_table_j1")


def add_parser(subparsers):
    p = subparsers.add_parser(
        "info",
        help="configuration summary with Table J-1 names",
        description="The aircraft's derived quantities and every parameter with its Table J-1 name, "
        "mnemonic, symbol and unit.",
        epilog=EPILOG,
    )
    add_common_options(p)
    p.set_defaults(func=run)
    return p


def derived(ac) -> dict:
    """The derived quantities shown in the summary, ``{name_unit: value}``."""
    d = ac.derived
    return {
        "disk_area_ft2": d.disk_area,
        "tip_speed_ft_s": d.tip_speed,
        "solidity_geometric": d.solidity_geometric,
        "solidity_table": ac.main_rotor.solidity,
        "mass_slug": d.mass,
        "tr_gear_ratio": d.tr_gear_ratio,
    }


def parameters(ac) -> list:
    """A dict per parameter (:data:`COLUMNS`); vector values as lists."""
    from helidyn.config.loader import iter_parameters

    return [
        {
            "section": sec,
            "key": prm.key,
            "mnemonic": prm.mnemonic,
            "symbol": prm.symbol,
            "value": list(value) if isinstance(value, tuple) else value,
            "unit": prm.unit,
            "name": prm.name,
            "in_table_j1": bool(prm.table),
        }
        for sec, prm, value in iter_parameters(ac)
    ]


def document(ac) -> dict:
    from helidyn import __version__

    return {
        "helidyn_version": __version__,
        "aircraft": ac.name,
        "description": ac.description,
        "source": ac.source_file,
        "derived": derived(ac),
        "parameters": parameters(ac),
    }


def rows(ac) -> list:
    out = [list(COLUMNS)]
    for p in parameters(ac):
        v = p["value"]
        value = " ".join(repr(x) for x in v) if isinstance(v, list) else (repr(v) if isinstance(v, float) else v)
        out.append([value if k == "value" else p[k] for k in COLUMNS])
    return out


def text(ac, quiet=False) -> list:
    d = ac.derived
    lines = [
        f"{ac.name}: {ac.description}",
        f"  source: {ac.source_file}",
        f"  disk area {d.disk_area:.1f} ft^2, tip speed {d.tip_speed:.1f} ft/s, "
        f"solidity {d.solidity_geometric:.5f} (table {ac.main_rotor.solidity}), "
        f"mass {d.mass:.2f} slug, TR gear ratio {d.tr_gear_ratio:.3f}",
    ]
    if quiet:
        return lines
    section = None
    from helidyn.config.loader import iter_parameters

    for sec, prm, value in iter_parameters(ac):
        if sec != section:
            section = sec
            lines += ["", f"[{sec}]"]
        val = (
            ", ".join(f"{v:g}" for v in value)
            if isinstance(value, tuple)
            else (f"{value:g}" if isinstance(value, float) else str(value))
        )
        origin = "" if prm.table else "  (not in Table J-1)"
        lines.append(
            f"  {prm.key:<20} {prm.mnemonic or '-':<8} {prm.symbol:<14} {val:>14} {prm.unit:<16} {prm.name}{origin}"
        )
    return lines


def run(args) -> int:
    output_dir(args)
    ac = aircraft(args)
    if args.quiet and args.format == "text":  # --quiet keeps the summary, drops the parameter list
        for line in text(ac, quiet=True):
            print(line)
    else:
        emit(args, text(ac), rows(ac), document(ac))
    path = write_output(args, "info", rows(ac), document(ac))
    if path:
        status(args, f"written: {path}")
    return 0
