"""The ``helidyn`` command line: a thin layer over the Python API.

Every command accepts ``--aircraft FILE`` (or a built-in name), repeated
``--set NAME=VALUE`` overrides and ``--quiet``.  Quantities take units:
``--speed 60kt``, ``--climb 500fpm``, ``--bank 30deg``.  stdout holds the result only, in
``--format text|json|csv`` (``jsonl`` for a sweep and a simulation's history; JSON is strict:
non-finite numbers are null);
status lines (progress, ``written: ...``) go to stderr (docs/cli.md).  Errors are one line
on stderr: exit code 2 for a usage error, 1 for a run that failed (a trim that
does not converge), 3 for an internal error, 130 when interrupted
(docs/howto/errors.md).

This module is the parser, the error handling and the exit codes; each verb is a module of
:mod:`helidyn.cli.commands` with ``add_parser(subparsers)`` and ``run(args) -> int``, and what
the verbs share is in :mod:`helidyn.cli.common`.  :func:`main` can be called in process, again
and again: it keeps no state, writes to ``sys.stdout``/``sys.stderr`` as they are when it runs,
returns the exit code (never calls ``sys.exit``) and leaves the signal handlers as it found them.
"""

from __future__ import annotations

import argparse
import os
import sys

from helidyn.cli.commands import fly, hq, info, linearize, modes, replay, report, simulate, study, sweep, trim, validate
from helidyn.cli.commands import joystick as joystick_command
from helidyn.cli.common import CliError, HelpFormatter, RunFailed

EPILOG = """examples:
  helidyn info
  helidyn trim --speed 60kt
  helidyn trim --speed 60kt --format json | jq .power_hp.total
  helidyn trim --speed 80kt --bank 30deg --altitude 2000ft
  helidyn sweep --from 0kt --to 150kt --step 10kt --output out/sweep
  helidyn linearize --speed 100kt --output out/lin --format json
  helidyn modes --speed 60kt --full
  helidyn hq --speed 60kt --scas ah1g_example
  helidyn simulate --speed 60kt --duration 10s --input lon=doublet,amplitude=0.5,start=1,width=1
  helidyn simulate --speed 80kt --altitude 500ft --turbulence moderate --seed 1 --scas ah1g_example
  helidyn report --output out/report
  helidyn study run example --output out/study      (Dask; helidyn study --help)

output: --format text|json|csv (jsonl for sweep, simulate) chooses what stdout gets; status lines go to stderr.
exit codes: 0 success, 1 run failed (no trim, ground impact, envelope, diverged), 2 usage error,
  3 internal error, 130 interrupted, 141 stdout closed (docs/cli.md, docs/howto/errors.md)
shell completion: helidyn --print-completion bash > ~/.local/share/bash-completion/completions/helidyn
"""

# the verbs of the main parser, in the order of ``helidyn --help``; ``study`` is parsed by its own
# parser (helidyn.study.cli), but is registered here too for the help and the shell completion
COMMANDS = (info, trim, sweep, linearize, modes, hq, simulate, report, fly, joystick_command, validate, replay, study)

__all__ = ["CliError", "RunFailed", "COMMANDS", "EPILOG", "announcer", "build_parser", "main", "program"]


class Parser(argparse.ArgumentParser):
    """An argument parser whose help keeps the line breaks of its texts and shows the defaults
    (:class:`helidyn.cli.common.HelpFormatter`); the parsers of the verbs are of this class too."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        description = kwargs.get("description")
        if description and "\n" not in description:  # one paragraph: wrapped here, the epilog is kept as written
            import textwrap

            kwargs["description"] = textwrap.fill(description, 100)
        super().__init__(*args, **kwargs)


class _PrintCompletion(argparse.Action):
    """``--print-completion bash|zsh``: the shell completion script (by shtab) on stdout, then exit 0."""

    def __call__(self, parser, namespace, values, option_string=None):
        try:
            import shtab
        except ImportError:
            parser.error("--print-completion needs shtab: pip install shtab")
        _mark_paths(parser, shtab)
        sys.stdout.write(shtab.complete(parser, shell=values))
        sys.stdout.flush()
        parser.exit(0)


def _mark_paths(parser, shtab):
    """Let the shell complete file names for the options and arguments that take a file, and directory
    names for those that take a directory (by their metavar)."""
    for action in parser._actions:
        metavar = action.metavar if isinstance(action.metavar, str) else None
        if metavar in ("FILE", "PNG") or action.dest == "file":
            action.complete = shtab.FILE
        elif metavar == "DIR" or action.dest == "dir":
            action.complete = shtab.DIRECTORY
        if isinstance(action, argparse._SubParsersAction):
            for child in dict.fromkeys(action.choices.values()):
                _mark_paths(child, shtab)


def build_parser():
    ap = Parser(
        prog="helidyn",
        description="NASA TM-84281 helicopter model (AH-1G built in).",
        epilog=EPILOG,
    )
    from helidyn import __version__

    ap.add_argument("--version", action="version", version=f"helidyn {__version__}")
    ap.add_argument(
        "--print-completion",
        action=_PrintCompletion,
        choices=("bash", "zsh"),
        metavar="{bash,zsh}",
        help='print the shell completion script for bash or zsh and exit (docs/cli.md, "Shell completion")',
    )
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=Parser)
    for command in COMMANDS:
        command.add_parser(sub)
    return ap


def _join_negative_values(argv):
    """Let ``--climb -500fpm`` mean ``--climb=-500fpm`` (argparse would read -500fpm as an option)."""
    out = []
    i = 0
    while i < len(argv):
        a = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else ""
        if (
            a.startswith("--")
            and "=" not in a
            and len(nxt) > 1
            and nxt[0] == "-"
            and (nxt[1].isdigit() or nxt[1] == ".")
        ):
            out.append(f"{a}={nxt}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def main(argv=None, *, program=False) -> int:
    """Run one ``helidyn`` command line (default ``sys.argv[1:]``); returns the exit code.

    0 success; 1 a run that failed (a trim that does not converge: :class:`RunFailed`), a simulation,
    flight or replay that did not complete cleanly, or a failed validation; 2 a usage error or a one-line
    error (also an output the system cannot write: a full disk); 3 an internal error; 130 interrupted;
    141 stdout closed by its reader (``helidyn trim | head``), as Unix tools.  ``--help`` and
    ``--version`` return 0.  A compilation by numba (the first run after an install or an upgrade)
    is announced on stderr, with the time it took.

    ``program=True`` (from :func:`program` only): this process is the ``helidyn`` program and will
    end with the command, so the command may choose how the model runs in it.  A command whose
    compiled work is the single-vehicle entry points only (``ahead_of_time(args)`` of its module
    true: simulate, trim, linearize, modes, sweep) runs on the module compiled ahead of time
    (:func:`helidyn._jit.ahead_of_time`) when it is built, without importing numba; otherwise a
    command whose work is a few hundred model evaluations (``interpreted(args)`` true: trim,
    linearize, modes, a short sweep) runs the model as plain Python, without loading numba.
    ``HELIDYN_NO_JIT`` set overrides both (``0``: the JIT, ``1``: plain Python, for every command);
    ``HELIDYN_AOT=0`` turns the ahead-of-time module off.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    from helidyn import _jit

    announcing = _jit.announce_compilation(announcer())
    try:
        with _SignalsRestored():
            try:
                return _run(argv, program)
            except SystemExit as exc:  # argparse: usage errors (2), --help and --version (0)
                return _exit_code(exc)
    finally:
        _jit.announce_compilation(announcing)


def program() -> int:
    """The ``helidyn`` program: the installed script, ``python -m helidyn`` and ``python -m helidyn.cli``.

    :func:`main` with ``program=True`` on ``sys.argv[1:]``.  At the end the objects left are frozen
    out of the garbage collector (``gc.freeze``): the process is about to exit, and collecting the
    compiler's hundreds of thousands of objects at exit took about 0.2 s.
    """
    code = main(program=True)
    import gc

    gc.freeze()
    return code


def announcer(stream=None, hint=True):
    """A callback for :func:`helidyn._jit.announce_compilation` that prints to stderr: one line as the
    first compilation starts, then one per compiled entry point with the time it took, so the wait
    after an install is never silent (a load from the cache prints nothing).  ``hint``: the first line
    names ``python -m helidyn.warm`` (not when warm itself compiles)."""
    started = False

    def announce(name, seconds):
        nonlocal started
        out = stream or sys.stderr
        if seconds is None and not started:
            started = True
            print(
                "helidyn: compiling the model for this machine (the first run after an install or an upgrade, "
                "about a minute; cached afterwards"
                + (
                    "; `python -m helidyn.warm` compiles it ahead, with the faster-starting ahead-of-time core"
                    if hint
                    else ""
                )
                + ") ...",
                file=out,
                flush=True,
            )
        elif seconds is not None:
            print(f"helidyn: compiling {name} took {seconds:.1f} s", file=out, flush=True)

    return announce


def _run(argv, program=False):
    if argv[:1] == [study.NAME]:
        # large studies on Dask: helidyn study run FILE | resume DIR | summary DIR (helidyn.study)
        return study.run(argv)
    args = build_parser().parse_args(_join_negative_values(argv))
    if program and not os.environ.get("HELIDYN_NO_JIT"):  # unset or empty: the command chooses
        from helidyn import _jit

        command = sys.modules[args.func.__module__]
        ahead, interpreted = getattr(command, "ahead_of_time", None), getattr(command, "interpreted", None)
        if ahead is not None and ahead(args) and _jit.ahead_of_time():
            pass  # the entry points compiled ahead of time; numba is never imported
        elif interpreted is not None and interpreted(args):
            _jit.interpret()
    from helidyn.config.loader import ConfigError

    try:
        return args.func(args)
    except RunFailed as exc:  # the command line was fine; what it asked for could not be done
        print(f"helidyn: error: {exc}", file=sys.stderr)
        return 1
    except (ConfigError, CliError, ValueError, ImportError) as exc:
        print(f"helidyn: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("helidyn: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of stdout stopped reading (``helidyn trim | head``): as Unix tools
        try:
            sys.stdout = open(os.devnull, "w")  # nothing more reaches the closed pipe, not even at exit
        except OSError:  # pragma: no cover
            pass
        return 141
    except OSError as exc:  # the system could not do what was asked (a full disk, a file-size limit)
        name = f"{exc.filename}: " if exc.filename and str(exc.filename) not in str(exc.strerror or "") else ""
        print(f"helidyn: error: {name}{exc.strerror or exc}", file=sys.stderr)
        return 1
    except Exception as exc:  # an internal error: one line, the traceback on request
        if os.environ.get("HELIDYN_DEBUG"):
            raise
        print(
            f"helidyn: internal error: {type(exc).__name__}: {exc} (set HELIDYN_DEBUG=1 for the traceback; "
            "please report it)",
            file=sys.stderr,
        )
        return 3


def _exit_code(exc: SystemExit) -> int:
    """The process exit status ``sys.exit(exc.code)`` would give."""
    code = exc.code
    if code is None:
        return 0
    if isinstance(code, int):
        return code
    print(code, file=sys.stderr)
    return 1


class _SignalsRestored:
    """SIGINT and SIGTERM handlers as they were before the command (on the main thread)."""

    def __enter__(self):
        import signal
        import threading

        self.saved = {}
        if threading.current_thread() is threading.main_thread():
            self.saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
        return self

    def __exit__(self, *exc):
        import signal

        for s, handler in self.saved.items():
            if handler is not None and signal.getsignal(s) is not handler:
                signal.signal(s, handler)
        return False


if __name__ == "__main__":  # pragma: no cover
    sys.exit(program())
