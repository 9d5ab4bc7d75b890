"""``helidyn study``: large studies on Dask (``run FILE | resume DIR | summary DIR``), by :mod:`helidyn.study`.

The study verb has its own parser, options, help and exit codes, those of the study package.  The
main parser therefore does not know it: :func:`helidyn.cli.main.main` hands a command line whose first
word is ``study`` to :func:`run` whole, before parsing (so ``helidyn --help`` mentions it in its
examples only, and ``helidyn study --help`` is the study package's help).  :func:`add_parser` is kept
for the uniform interface of the verbs and registers nothing.
"""

from __future__ import annotations

NAME = "study"


def add_parser(subparsers):
    """Nothing to register: ``helidyn study ...`` never reaches the main parser (see the module)."""
    return None


def run(argv) -> int:
    """Run ``helidyn study ...``; ``argv`` is the argument list (it may start with ``"study"``)."""
    from helidyn.study import main as study_main

    return study_main(list(argv))
