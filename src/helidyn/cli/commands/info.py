"""``helidyn info``: the configuration summary with Table J-1 names."""

from __future__ import annotations

from helidyn.cli.common import add_common_options, aircraft


def add_parser(subparsers):
    p = subparsers.add_parser("info", help="configuration summary with Table J-1 names")
    add_common_options(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from helidyn.config.loader import iter_parameters

    ac = aircraft(args)
    d = ac.derived
    print(f"{ac.name}: {ac.description}")
    print(f"  source: {ac.source_file}")
    print(
        f"  disk area {d.disk_area:.1f} ft^2, tip speed {d.tip_speed:.1f} ft/s, "
        f"solidity {d.solidity_geometric:.5f} (table {ac.main_rotor.solidity}), "
        f"mass {d.mass:.2f} slug, TR gear ratio {d.tr_gear_ratio:.3f}"
    )
    if args.quiet:
        return 0
    section = None
    for sec, prm, value in iter_parameters(ac):
        if sec != section:
            section = sec
            print(f"\n[{sec}]")
        val = (
            ", ".join(f"{v:g}" for v in value)
            if isinstance(value, tuple)
            else (f"{value:g}" if isinstance(value, float) else str(value))
        )
        origin = "" if prm.table else "  (not in Table J-1)"
        print(f"  {prm.key:<20} {prm.mnemonic or '-':<8} {prm.symbol:<14} {val:>14} {prm.unit:<16} {prm.name}{origin}")
    return 0
