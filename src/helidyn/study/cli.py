"""``helidyn study run FILE | resume DIR | summary DIR``: the command line of studies."""

from __future__ import annotations

import argparse
import errno
import sys
from pathlib import Path

from helidyn.cli.common import writable_directory
from helidyn.study.errors import StudyError
from helidyn.study.executors import _check_where
from helidyn.study.run import StudyRun, _SigTerm, resume_study, run_study
from helidyn.study.spec import load_study
from helidyn.study.summary import summarize


def _parser():
    ap = argparse.ArgumentParser(
        prog="helidyn study",
        description="Large studies: grids and Monte Carlo of trims, "
        "linear models and simulations, run with Dask, results in Parquet.",
        epilog="examples:\n  helidyn study run example --output out/study/example\n"
        "  helidyn study run my_study.toml --workers 2\n"
        "  helidyn study run my_study.toml --scheduler tcp://127.0.0.1:8786\n"
        "  helidyn study resume out/study/example\n  helidyn study summary out/study/example",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = ap.add_subparsers(dest="action", required=True, metavar="ACTION")

    def where(p):
        p.add_argument(
            "--scheduler",
            metavar="ADDR",
            help="Dask scheduler address (tcp://host:port), 'local' for a "
            "LocalCluster or 'inprocess' (default: chosen from the amount of work)",
        )
        p.add_argument(
            "--workers",
            type=int,
            metavar="N",
            help="LocalCluster worker processes (default: one per core; 0: in-process)",
        )
        p.add_argument("--batch-size", dest="batch_size", type=int, metavar="N", help="cases per Dask task")
        p.add_argument(
            "--max-cases",
            dest="max_cases",
            type=int,
            metavar="N",
            help="compute at most N missing cases, then stop (resume later)",
        )
        p.add_argument("--quiet", action="store_true", help="print nothing but errors")

    p = sub.add_parser("run", help="run a study file (or the built-in 'example')")
    p.add_argument("file", metavar="FILE")
    p.add_argument("--output", metavar="DIR", help="output directory (default out/study/<name>)")
    p.add_argument("--overwrite", action="store_true", help="replace another study in DIR")
    where(p)
    p = sub.add_parser("resume", help="continue an interrupted study: compute only the missing cases")
    p.add_argument("dir", metavar="DIR")
    p.add_argument("--retry-failed", dest="retry_failed", action="store_true", help="compute failed cases again")
    where(p)
    p = sub.add_parser("summary", help="plots and Monte Carlo statistics of a study directory")
    p.add_argument("dir", metavar="DIR")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    return ap


def _print_run(run: StudyRun):
    print(run.describe())
    for cid, stage, msg in run.failures[:8]:
        print(f"  failed {cid} ({stage}): {msg}")
    if run.results_path:
        print(f"results: {run.results_path}")
    if run.summary is not None:
        print(run.summary.text)
        print("summary files: " + ", ".join(run.summary.files))


def main(argv=None) -> int:
    """``helidyn study run FILE | resume DIR | summary DIR``; returns the exit code.

    Errors are one line on stderr with exit code 2; an interrupted run exits with 130.
    ``argv`` may start with ``"study"`` (the whole ``helidyn`` command line) or not.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["study"]:
        argv = argv[1:]
    args = _parser().parse_args(argv)
    out_dir = None
    try:
        if args.action == "summary":
            with _SigTerm():
                s = summarize(args.dir)
            if not args.quiet:
                print(s.text)
                print("summary files: " + ", ".join(s.files))
            return 0
        _check_where(args.scheduler, args.workers)  # the options first: nothing written for a bad one
        if args.batch_size is not None and args.batch_size < 1:
            raise StudyError("", "batch_size", args.batch_size, "an integer >= 1")
        if args.max_cases is not None and args.max_cases < 0:
            raise StudyError("", "max_cases", args.max_cases, "an integer >= 0")
        kw = dict(
            scheduler=args.scheduler,
            workers=args.workers,
            batch_size=args.batch_size,
            max_cases=args.max_cases,
            progress=not args.quiet,
        )
        if args.action == "run":
            st = load_study(args.file)
            out_dir = args.output or str(Path("out") / "study" / st.name)
            writable_directory(out_dir, "--output")  # before any case runs
            if not args.quiet:
                print(
                    f"study {st.name!r}: {st.n_cases} cases in {len(st.spec['groups'])} group"
                    f"{'s' if len(st.spec['groups']) != 1 else ''}; output {out_dir}"
                )
            run = run_study(st, out_dir, overwrite=args.overwrite, **kw)
        else:
            out_dir = args.dir
            run = resume_study(args.dir, retry_failed=args.retry_failed, **kw)
        if not args.quiet:
            _print_run(run)
        return 0
    except KeyboardInterrupt:
        print(
            "helidyn: interrupted; finished cases are saved"
            + (f"; resume with: helidyn study resume {out_dir}" if out_dir else ""),
            file=sys.stderr,
        )
        return 130
    except StudyError as exc:
        if not exc.file and exc.key in OPTIONS:  # an argument of run_study: name the option it came from
            print(f"helidyn: error: {OPTIONS[exc.key]} {exc.value}: {exc.allowed}", file=sys.stderr)
        else:
            print(f"helidyn: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, ImportError) as exc:
        print(f"helidyn: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a file of the study directory that cannot be written or read
        print(f"helidyn: error: {_os_error(exc)}", file=sys.stderr)
        return 2


#: the arguments of run_study/resume_study that come from an option of the command line
OPTIONS = {
    "workers": "--workers",
    "batch_size": "--batch-size",
    "max_cases": "--max-cases",
    "scheduler": "--scheduler",
}


def _os_error(exc: OSError) -> str:
    """``path: reason`` of an OSError, without its class name or errno."""
    reason = "permission denied" if exc.errno in (errno.EACCES, errno.EPERM) else (exc.strerror or str(exc)).lower()
    return f"{exc.filename}: {reason}" if exc.filename else reason


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
