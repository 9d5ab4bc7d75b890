"""``helidyn validate``: regenerate the validation record (the verification evidence in human form)."""

from __future__ import annotations


def add_parser(subparsers):
    p = subparsers.add_parser(
        "validate",
        help="regenerate the validation record (verification evidence in human form)",
        epilog="example: helidyn validate --output out/validation",
    )
    p.add_argument("--output", metavar="DIR", help="where to write validation.md and validation.json")
    p.add_argument("--quick", action="store_true", help="fewer random states and a shorter turbulence run")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from helidyn.cli.common import output_dir
    from helidyn.verification.record import validation_record, write_record

    out = output_dir(args, "out/validation")  # checked before the checks run
    checks = validation_record(quick=args.quick)
    path = write_record(checks, out)
    if not args.quiet:
        for c in checks:
            print(f"  {'pass' if c.passed else 'FAIL'}  {c.area}: {c.name}: {c.measured}")
        print(f"validation record: {path}")
    return 0 if all(c.passed for c in checks) else 1
