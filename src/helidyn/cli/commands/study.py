"""``helidyn study``: large studies on Dask (``run FILE | resume DIR | summary DIR``), by :mod:`helidyn.study`.

The study verb has its own options, help and exit codes, those of the study package, and its own
parser: :func:`helidyn.cli.main.main` hands a command line whose first word is ``study`` to
:func:`run` whole, before parsing.  The options are declared here, by :func:`add_arguments`, for
both: the study package's parser (:func:`helidyn.study.cli.main`) and the ``study`` entry that
:func:`add_parser` registers in the main parser, so that ``helidyn --help`` lists the verb and the
shell completion knows its actions and options.
"""

from __future__ import annotations

import argparse

NAME = "study"

DESCRIPTION = (
    "Large studies: grids and Monte Carlo of trims, linear models and simulations, run with Dask, results in Parquet."
)
EPILOG = """examples:
  helidyn study run example --output out/study/example
  helidyn study run my_study.toml --workers 2
  helidyn study run my_study.toml --scheduler tcp://127.0.0.1:8786
  helidyn study resume out/study/example
  helidyn study summary out/study/example
  helidyn study summary out/study/example --format json
"""


def add_parser(subparsers):
    """The ``study`` entry of the main parser, for ``helidyn --help`` and the shell completion (a
    command line starting with ``study`` is parsed by the study package's own parser)."""
    p = subparsers.add_parser(
        NAME,
        help="large studies on Dask: run FILE | resume DIR | summary DIR",
        description=DESCRIPTION,
        epilog=EPILOG,
    )
    add_arguments(p)
    p.set_defaults(func=_by_study_parser)
    return p


def _by_study_parser(args):  # pragma: no cover - main() hands "study ..." to run() before parsing
    raise RuntimeError("helidyn study is parsed by helidyn.study.cli")


def add_arguments(ap) -> None:
    """The actions ``run``, ``resume``, ``summary`` and their options, on parser ``ap``."""
    from helidyn.cli.common import HelpFormatter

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
        p.add_argument(
            "--batch-size", dest="batch_size", type=int, metavar="N", help="cases per Dask task (default: automatic)"
        )
        p.add_argument(
            "--max-cases",
            dest="max_cases",
            type=int,
            metavar="N",
            help="compute at most N missing cases, then stop (resume later; default: all)",
        )
        common(p)

    def common(p):
        p.add_argument(
            "--format",
            choices=("text", "json", "jsonl"),
            default="text",
            help="what stdout gets: text, the outcome as one strict JSON document, or jsonl (run, resume: a "
            "progress line as each batch of cases is saved, then the outcome; status lines go to stderr)",
        )
        p.add_argument("--quiet", action="store_true", help="print nothing but errors")

    kw = dict(formatter_class=HelpFormatter)
    p = sub.add_parser("run", help="run a study file (or the built-in 'example')", **kw)
    p.add_argument("file", metavar="FILE", help="study TOML file or built-in name (example)")
    p.add_argument("--output", metavar="DIR", help="output directory (default: out/study/<name>)")
    p.add_argument("--overwrite", action="store_true", help="replace another study in DIR")
    where(p)
    p = sub.add_parser("resume", help="continue an interrupted study: compute only the missing cases", **kw)
    p.add_argument("dir", metavar="DIR", help="the study's output directory")
    p.add_argument("--retry-failed", dest="retry_failed", action="store_true", help="compute failed cases again")
    where(p)
    p = sub.add_parser("summary", help="plots and Monte Carlo statistics of a study directory", **kw)
    p.add_argument("dir", metavar="DIR", help="the study's output directory")
    common(p)


def parser(prog="helidyn study"):
    """The study package's own parser (:func:`helidyn.study.cli.main`)."""
    import textwrap

    from helidyn.cli.common import HelpFormatter

    ap = argparse.ArgumentParser(
        prog=prog, description=textwrap.fill(DESCRIPTION, 100), epilog=EPILOG, formatter_class=HelpFormatter
    )
    add_arguments(ap)
    return ap


def run(argv) -> int:
    """Run ``helidyn study ...``; ``argv`` is the argument list (it may start with ``"study"``)."""
    from helidyn.study import main as study_main

    return study_main(list(argv))
