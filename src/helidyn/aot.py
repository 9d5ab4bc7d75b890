"""Build the ahead-of-time compiled core: ``python -m helidyn.aot`` (``python -m helidyn.warm`` runs it).

A process that calls compiled code through numba's JIT imports numba (0.3-0.5 s on the project's
2-core machine) and loads each entry point from numba's cache (about 0.5 s for the four of
``helidyn simulate``) before it computes anything: more than the whole of a 1000 s simulation.
This module compiles the entry points that single-vehicle commands call from Python (each marked
:func:`helidyn._jit.entry` where it is defined: the derivative, the simulation loop, the CSV
encoder) into one CPython extension module with numba's ahead-of-time compiler
(``numba.pycc``), at :func:`helidyn._jit.aot_path`.  A command that opts in
(:func:`helidyn._jit.ahead_of_time`) then starts in about the time of ``import numpy``.

How it is built, and why the results do not change:

* Each entry point is exported through a one-line wrapper that calls the JIT-compiled function, so
  the machine code inside is numba's own for that function, with its own options (``fastmath``,
  ``error_model``, ``nogil``), for this machine's processor (``target_cpu = host``, as the JIT).
  Built after the JIT cache is warm (``python -m helidyn.warm`` does both), the module links the
  cached code, and the build takes some 10-20 s instead of minutes.  tests/integration/test_aot.py
  checks that runs through the module and through the JIT agree bit for bit.
* The wrapper releases the GIL while it runs (as the JIT's ``nogil=True``), so the history writer
  thread encodes a block while the loop computes the next one.  ``numba.pycc`` offers no switch for
  that, so its compilation flags get ``release_gil`` (and numba's ``error_model="numpy"``, the
  project's choice) for the wrappers it builds here.
* A function compiled with ``parallel=True`` (the CSV encoder, ``prange`` over blocks of rows)
  cannot be built ahead of time; ``serial=True`` entries are built from the plain Python function,
  where ``prange`` is ``range``: the same text, one block at a time (the history writer,
  :func:`helidyn.io.tables.encode_row_parts`, runs it in a thread per core).

It needs a C compiler and setuptools (``numba.pycc`` links the module with them); without them,
or with ``HELIDYN_NO_JIT`` set, nothing is built and every command uses the JIT.  ``numba.pycc``
is marked for deprecation by numba; should it go, the build says so and the JIT remains.
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import time
import warnings
from pathlib import Path

#: the modules that define the entry points (importing them registers each in _jit.ENTRY_POINTS)
MODULES = ("helidyn.model.rigid_body", "helidyn.model.assembly", "helidyn.integrate.loop", "helidyn.io.csvtext")


def _wrapper(name, func, signature):
    """``def name(a0, a1, ...): return func(a0, a1, ...)`` for a signature of n arguments."""
    from numba.core import sigutils

    args, _return = sigutils.normalize_signature(signature)
    nargs = len(args)
    names = ", ".join(f"a{i}" for i in range(nargs))
    scope = {"func": func}
    exec(f"def {name}({names}):\n    return func({names})\n", scope)  # noqa: S102 - text built here
    return scope[name]


def build(path=None, log=None) -> Path | None:
    """Compile the entry points into the module at ``path`` (default :func:`helidyn._jit.aot_path`);
    returns its path, or None when it cannot be built here (the reason goes to ``log``)."""
    from helidyn import _jit

    say = log or (lambda msg: None)
    if _jit._aot is not None:
        raise RuntimeError("this process runs on the ahead-of-time module; build it from another")
    path = path or _jit.aot_path()
    nb = _jit._load_numba()
    if nb is None or path is None:
        say("not built: the compiler is off (HELIDYN_NO_JIT) or numba is missing")
        return None
    import importlib

    for m in MODULES:
        importlib.import_module(m)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numba's notice that pycc is pending deprecation
            import numba.pycc.compiler as pycc_compiler
            from numba.pycc import CC
    except ImportError as exc:  # pragma: no cover - numba without pycc, or no setuptools
        say(f"not built: numba's ahead-of-time compiler is not available ({exc})")
        return None

    base = pycc_compiler.Flags

    class Flags(base):  # the wrappers: the GIL released, division as NumPy does it
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.release_gil = True
            self.error_model = "numpy"

    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=".build-", dir=final.parent))
    name = final.name.split(".", 1)[0]
    try:
        cc = CC(name)
        cc.output_dir = str(work)
        cc.target_cpu = "host"
        cc.verbose = False
        for export, (func, signature, serial) in sorted(_jit.ENTRY_POINTS.items()):
            body = func.py_func if serial else _wrapper(export, func, signature)
            cc.export(export, signature)(body)
        pycc_compiler.Flags = Flags
        try:
            cc.compile()
        finally:
            pycc_compiler.Flags = base
        built = [p for p in work.iterdir() if p.name.startswith(name) and p.suffix in (".so", ".pyd")]
        if not built:  # pragma: no cover
            say("not built: the compiler wrote no module")
            return None
        os.replace(built[0], final)  # whole or not at all: a process never loads half a file
    except Exception as exc:  # a missing C compiler, a linker error: the JIT remains
        say(f"not built: {type(exc).__name__}: {exc}".splitlines()[0])
        return None
    finally:
        shutil.rmtree(work, ignore_errors=True)
    _remove_old(final)
    return final


def _remove_old(final: Path, keep: int = 4):
    """Keep the modules of the four most recent source versions (as numba's cache does)."""
    try:
        dirs = sorted(final.parent.parent.glob("aot-*"), key=lambda d: d.stat().st_mtime)[:-keep]
        for d in dirs:
            if d != final.parent:
                shutil.rmtree(d, ignore_errors=True)
    except OSError:  # pragma: no cover
        pass


def main() -> int:
    t0 = time.perf_counter()
    path = build(log=lambda msg: print(f"helidyn: ahead-of-time core {msg}", file=sys.stderr))
    if path is None:
        return 1
    print(f"helidyn: the ahead-of-time core is ready in {path} ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
