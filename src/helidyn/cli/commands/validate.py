"""``helidyn validate``: regenerate the validation record (the verification evidence in human form)."""

from __future__ import annotations

from helidyn.cli.common import add_format_option, emit, status

#: the columns of ``--format csv``: a row per check
COLUMNS = ("area", "name", "reference", "measured", "tolerance", "passed", "seconds")


def add_parser(subparsers):
    p = subparsers.add_parser(
        "validate",
        help="regenerate the validation record (verification evidence in human form)",
        description="Run the validation checks (helidyn against references independent of its code) "
        "and write validation.md and validation.json; exit 1 when a check fails.",
        epilog="""examples:
  helidyn validate --output out/validation
  helidyn validate --quick --format json | jq '.checks[] | select(.passed | not)'
""",
    )
    p.add_argument(
        "--output", metavar="DIR", help="where to write validation.md and validation.json (default: out/validation)"
    )
    p.add_argument("--quick", action="store_true", help="fewer random states and a shorter turbulence run")
    add_format_option(p, ("text", "json", "csv"))
    p.add_argument("--quiet", action="store_true", help="no status lines; the text lists only failed checks")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from dataclasses import asdict

    from helidyn.cli.common import output_dir
    from helidyn.verification.record import validation_record, write_record

    out = output_dir(args, "out/validation")  # checked before the checks run
    checks = validation_record(quick=args.quick)
    path = write_record(checks, out)
    passed = all(c.passed for c in checks)
    records = [asdict(c) for c in checks]
    text = [f"  {'pass' if c.passed else 'FAIL'}  {c.area}: {c.name}: {c.measured}" for c in checks]
    emit(
        args,
        text,
        [list(COLUMNS)] + [[r[k] for k in COLUMNS] for r in records],
        {"passed": passed, "n_checks": len(checks), "n_failed": sum(not c.passed for c in checks), "checks": records},
    )
    if args.quiet and args.format == "text":  # a failed check is reported even with --quiet
        for line, c in zip(text, checks, strict=True):
            if not c.passed:
                print(line)
    status(args, f"validation record: {path}")
    return 0 if passed else 1
