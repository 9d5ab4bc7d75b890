"""One switch between the compiled (numba) and the pure-Python model core.

Every numeric core function is written once, as plain Python over floats and
NumPy arrays, and decorated with :func:`njit`.  With numba available and
``HELIDYN_NO_JIT`` unset the functions are compiled (``cache=True``); with
``HELIDYN_NO_JIT=1`` they run as ordinary Python, which is slower but lets a
debugger step through the equations and gives the same results to round-off
(the compiled code may fuse a multiply and an add, see :func:`njit`).

Compiled functions bake in module-level constants of *other* modules (the
state and parameter layouts), while numba checks a cache entry only against
the function's own source file.  So the cache lives in a directory named
after a hash of the source of the compiled core (:data:`CORE`: the packages
and modules that hold compiled functions and everything they import): any
change there gets a fresh cache, never a stale one, while an edit of the CLI,
the studies or the docs keeps the compiled model (tests/unit/test_architecture.py
checks that compiled code lives in CORE and imports only from it).
``HELIDYN_CACHE_DIR`` overrides the parent directory (default: ``$XDG_CACHE_HOME/helidyn`` or ``~/.cache/helidyn``).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

DISABLED = os.environ.get("HELIDYN_NO_JIT", "") not in ("", "0")


#: the compiled core: these packages and modules (relative to the helidyn package) name the cache
CORE = ("model", "environment", "integrate", "_jit.py", "constants.py", "units.py")


def _source_hash(root=None) -> str:
    root = Path(root) if root is not None else Path(__file__).resolve().parent
    h = hashlib.sha1()
    files = []
    for part in CORE:
        p = root / part
        files += sorted(p.rglob("*.py")) if p.is_dir() else [p]
    for f in files:
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _cache_dir() -> str:
    base = os.environ.get("HELIDYN_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "helidyn"
    )
    return os.path.join(base, "numba-" + _source_hash())


CACHE_DIR = None
if not DISABLED:
    CACHE_DIR = _cache_dir()
    try:
        os.makedirs(CACHE_DIR, exist_ok=True)
    except OSError:  # pragma: no cover - read-only home: numba falls back to its own locations
        CACHE_DIR = None
    if CACHE_DIR is not None:
        os.environ.setdefault("NUMBA_CACHE_DIR", CACHE_DIR)
        # keep the caches of the four most recent source versions
        try:
            old = sorted(Path(CACHE_DIR).parent.glob("numba-*"), key=lambda d: d.stat().st_mtime)[:-4]
            import shutil

            for d in old:
                if str(d) != CACHE_DIR:
                    shutil.rmtree(d, ignore_errors=True)
        except OSError:  # pragma: no cover
            pass

try:  # pragma: no cover - depends on the environment
    import numba as _numba

    if CACHE_DIR is not None:
        _numba.config.CACHE_DIR = CACHE_DIR
except ImportError:  # pragma: no cover
    _numba = None
    DISABLED = True


def cache_is_cold() -> bool:
    """True when the compiled model is not yet in the cache (the first run compiles it)."""
    if DISABLED or CACHE_DIR is None:
        return False
    return not any(Path(CACHE_DIR).rglob("*.nbi"))


def python(func):
    """The plain-Python function behind a compiled one (``func`` itself when the compiler is off).

    For the odd call from Python to a small core function (a parameter computed once): the Python
    function gives the same number to round-off without loading compiled code, which costs a few
    milliseconds per function from the cache and its compilation after an install.
    """
    return getattr(func, "py_func", func)


def njit(func=None, *, nrt=False, **kwargs):
    """``numba.njit(cache=True, error_model="numpy", fastmath={"contract", "arcp"}, **kwargs)``.

    The identity when the compiler is disabled.

    Usable bare (``@njit``) or with options (``@njit(parallel=True)``).

    Defaults: no reference-counted memory manager (``nrt=False``; a function
    that creates arrays says ``@njit(nrt=True)``), ``error_model="numpy"``
    (division by zero gives inf/nan for the integrators' finiteness checks)
    and ``fastmath={"contract", "arcp"}`` only (FMA and reciprocal division;
    no finiteness, signed-zero, reassociation or approximate-function
    assumptions), so the compiled model agrees with the pure-Python path to
    round-off and a machine reproduces its own results bit for bit.  Why each
    option, what it costs and what triggers a second compilation:
    docs/internals.md.
    """

    def wrap(f):
        if DISABLED:
            return f
        opts = {"cache": True, "error_model": "numpy", "fastmath": {"contract", "arcp"}}
        if not nrt:
            opts["_nrt"] = False
        opts.update(kwargs)
        return _numba.njit(**opts)(f)

    return wrap(func) if func is not None else wrap
