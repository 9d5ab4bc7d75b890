"""``helidyn study run FILE | resume DIR | summary DIR``: the command line of studies."""

from __future__ import annotations

import errno
import sys
from pathlib import Path

from helidyn.cli.common import emit_json, emit_jsonl, writable_directory
from helidyn.study.errors import StudyError
from helidyn.study.executors import _check_where
from helidyn.study.run import StudyRun, _SigTerm, resume_study, run_study
from helidyn.study.spec import load_study
from helidyn.study.summary import summarize


def _parser():
    from helidyn.cli.commands.study import parser  # the options, shared with the main parser

    return parser()


def _summary_document(s):
    """The JSON document of a :class:`~helidyn.study.summary.Summary`."""
    return {"output_dir": str(s.output_dir), "files": list(s.files), "statistics": s.statistics}


def _run_document(run: StudyRun):
    """The JSON document of a :class:`~helidyn.study.run.StudyRun` (``helidyn study run|resume --format json``)."""
    return {
        "name": run.name,
        "output_dir": str(run.output_dir),
        "complete": run.complete,
        "n_cases": run.n_cases,
        "n_done": run.n_done,
        "n_failed": run.n_failed,
        "n_missing": run.n_missing,
        "n_done_before": run.n_done_before,
        "n_computed": run.n_computed,
        "seconds": run.seconds,
        "cases_per_s": run.rate,
        "executor": run.executor,
        "batch_size": run.batch_size,
        "results_path": run.results_path,
        "failures": [{"case_id": cid, "stage": stage, "message": msg} for cid, stage, msg in run.failures],
        "summary": None if run.summary is None else _summary_document(run.summary),
    }


def _print_run(run: StudyRun):
    print(run.describe())
    for cid, stage, msg in run.failures[:8]:
        print(f"  failed {cid} ({stage}): {msg}")
    if run.results_path:
        print(f"results: {run.results_path}")
    if run.summary is not None:
        print(run.summary.text)
        print("summary files: " + ", ".join(run.summary.files))


def _progress_lines(p, final=False):
    """``--format jsonl``: a progress record on stdout each time the study reports (a batch saved)."""
    import dataclasses

    emit_jsonl({"event": "progress", **dataclasses.asdict(p)})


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
            if args.format == "json":
                emit_json(_summary_document(s))
            elif args.format == "jsonl":
                emit_jsonl(_summary_document(s))
            elif not args.quiet:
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
            progress=_progress_lines if args.format == "jsonl" else not args.quiet,
        )
        if args.action == "run":
            st = load_study(args.file)
            out_dir = args.output or str(Path("out") / "study" / st.name)
            writable_directory(out_dir, "--output")  # before any case runs
            if not args.quiet:  # a status line: on stderr when stdout holds the JSON document
                groups = len(st.spec["groups"])
                print(
                    f"study {st.name!r}: {st.n_cases} cases in {groups} group{'s' if groups != 1 else ''}; "
                    f"output {out_dir}",
                    file=sys.stderr if args.format in ("json", "jsonl") else sys.stdout,
                )
            run = run_study(st, out_dir, overwrite=args.overwrite, **kw)
        else:
            out_dir = args.dir
            run = resume_study(args.dir, retry_failed=args.retry_failed, **kw)
        if args.format == "json":
            emit_json(_run_document(run))
        elif args.format == "jsonl":
            emit_jsonl({"event": "end", **_run_document(run)})
        elif not args.quiet:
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
