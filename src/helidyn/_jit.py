"""One switch between the compiled (numba) and the pure-Python model core.

Every numeric core function is written once, as plain Python over floats and
NumPy arrays, and decorated with :func:`njit`.  With numba available and
``HELIDYN_NO_JIT`` unset the functions are compiled (``cache=True``); with
``HELIDYN_NO_JIT=1`` they run as ordinary Python, which is slower but lets a
debugger step through the equations and gives the same results to round-off
(the compiled code may fuse a multiply and an add, see :func:`njit`).
numba is imported only when the first core function is decorated, so a process
that never imports the model, or that chose the Python model with
:func:`interpret` (``helidyn trim``), never pays for it (about 0.5 s to import
and 0.4 s more for the first compiled call, even from the cache).

Compiled functions bake in module-level constants of *other* modules (the
state and parameter layouts), while numba checks a cache entry only against
the function's own source file.  So the cache lives in a directory named
after a hash of the source of the compiled core (:data:`CORE`: the packages
and modules that hold compiled functions and everything they import): any
change there gets a fresh cache, never a stale one, while an edit of the CLI,
the studies or the docs keeps the compiled model (tests/unit/test_architecture.py
checks that compiled code lives in CORE and imports only from it).
``HELIDYN_CACHE_DIR`` overrides the parent directory (default: ``$XDG_CACHE_HOME/helidyn`` or ``~/.cache/helidyn``).
A compilation (a cache miss) can be announced: :func:`announce_compilation`.

The entry points a single-vehicle command calls from Python (the derivative, the simulation loop,
the CSV encoder; each marked :func:`entry` with its signature) are also compiled ahead of time into
one extension module, :mod:`helidyn.aot` (``python -m helidyn.warm`` builds it beside numba's cache,
in ``aot-<core hash>-np<NumPy version>``).  A command that needs nothing else calls
:func:`ahead_of_time` before it imports the core: with the module built for this source, the
process then never imports numba (0.3-0.5 s) nor loads its cache (0.5 s more for four entry
points): the entry points are the module's functions, bit for bit the same machine code as the
JIT's, and every other core function runs as plain Python.  ``HELIDYN_AOT=0`` turns it off.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

DISABLED = os.environ.get("HELIDYN_NO_JIT", "") not in ("", "0")


#: the compiled core: these packages and modules (relative to the helidyn package) name the cache
CORE = ("model", "environment", "integrate", "io/csvtext.py", "io/csvtables.py", "_jit.py", "constants.py", "units.py")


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


# numba's cache directory for this version of the core: the module attribute ``CACHE_DIR`` (None when
# the compiler is off), named on first use (hashing the core's source takes a few milliseconds that
# a command without the compiled model need not spend); created, and the caches of older versions
# removed, when numba is loaded
_cache = ...

_nb = None  # numba, once loaded (see _load_numba)
_aot = None  # the ahead-of-time compiled entry points (an extension module), once loaded (ahead_of_time)
#: the entry points marked by :func:`entry` in this process: export name -> (function, signature, serial)
ENTRY_POINTS: dict = {}
_compiled = 0  # functions handed to numba so far
_on_compile = None  # announce_compilation's callback
_announcer = None  # its numba event listener, once registered


def _cache_dir_now():
    global _cache
    if _cache is ...:
        _cache = None if DISABLED else _cache_dir()
    return _cache


def _load_numba():
    """numba, imported on first use (with the cache directory set up), or None without it."""
    global _nb, DISABLED, _cache, _announcer
    if _nb is not None or DISABLED:
        return _nb
    cache = _cache_dir_now()
    if cache is not None:
        try:
            os.makedirs(cache, exist_ok=True)
        except OSError:  # pragma: no cover - read-only home: numba falls back to its own locations
            cache = _cache = None
    # numba colours the message of every overload it tries and rejects while typing (thousands for
    # the model, none ever shown): about 5-8 % of the compile time
    os.environ.setdefault("NUMBA_DISABLE_ERROR_MESSAGE_HIGHLIGHTING", "1")
    if cache is not None:
        os.environ.setdefault("NUMBA_CACHE_DIR", cache)
        # keep the caches of the four most recent source versions
        try:
            old = sorted(Path(cache).parent.glob("numba-*"), key=lambda d: d.stat().st_mtime)[:-4]
            import shutil

            for d in old:
                if str(d) != cache:
                    shutil.rmtree(d, ignore_errors=True)
        except OSError:  # pragma: no cover
            pass
    try:  # pragma: no cover - depends on the environment
        import numba
    except ImportError:  # pragma: no cover
        DISABLED = True
        return None
    if cache is not None:
        numba.config.CACHE_DIR = cache
    _skip_blas_probe()
    _nb = numba
    if _on_compile is not None:
        _announcer = _register_announcer()
    return _nb


def _skip_blas_probe():
    """Import ``numba.np.arraymath`` without its BLAS probe importing all of ``scipy.linalg``.

    numba's first compiled call (even one loaded from the cache) imports ``numba.np.arraymath``, whose
    module-level probe ``import scipy.linalg.cython_blas`` runs the whole ``scipy.linalg`` package
    (0.3-0.45 s here) only to learn whether ``np.dot``-like functions can be compiled.  The model
    core calls no BLAS, so the probe gets a placeholder module while ``arraymath`` imports, and the
    placeholder is removed at once: a later real use of BLAS (numba compiling ``np.dot``, or
    anything importing SciPy) imports the real module.
    """
    import sys
    import types

    name = "scipy.linalg.cython_blas"
    if name in sys.modules or "numba.np.arraymath" in sys.modules:
        return
    placeholder = sys.modules[name] = types.ModuleType(name)
    try:
        import numba.np.arraymath  # noqa: F401
    except ImportError:  # pragma: no cover - numba rearranged: it imports it when it needs it
        pass
    finally:
        if sys.modules.get(name) is placeholder:
            del sys.modules[name]


def __getattr__(name):
    if name == "_numba":  # ``from helidyn._jit import _numba``: numba, loaded now (None when the compiler is off)
        return _load_numba()
    if name == "CACHE_DIR":
        return _cache_dir_now()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def interpret() -> bool:
    """Run the model core as plain Python in this process, without loading numba; True if it will.

    Only before the first core module is imported (afterwards its functions are compiled already,
    and the call returns False).  For programs whose whole work is a few hundred model evaluations
    (the ``helidyn trim`` command): numba's import and the first call of compiled code cost about
    0.9 s, and the compilation after an install about a minute, while the interpreted model takes
    about 0.3 ms per evaluation.
    """
    global DISABLED
    if not DISABLED and (_nb is not None or _compiled):
        return False
    DISABLED = True
    return True


def export_name(func) -> str:
    """The name of a core function in the ahead-of-time module: its module and name
    (``integrate_loop__run_chunk`` for :func:`helidyn.integrate.loop.run_chunk`)."""
    f = getattr(func, "py_func", func)
    return f"{f.__module__.removeprefix('helidyn.').replace('.', '_')}__{f.__name__}"


def aot_path() -> str | None:
    """Where the ahead-of-time module for this source, this Python and this NumPy lives (None when
    the compiler is off).  The directory is named like numba's cache (the hash of the core's source)
    plus the NumPy version, whose C interface the module was built against."""
    import sysconfig

    import numpy

    cache = _cache_dir_now()
    if cache is None:
        return None
    base, name = os.path.split(cache)
    folder = name.replace("numba-", "aot-", 1) + f"-np{numpy.__version__}"
    return os.path.join(base, folder, "helidyn_core" + (sysconfig.get_config_var("EXT_SUFFIX") or ".so"))


def ahead_of_time() -> bool:
    """Run this process on the ahead-of-time compiled entry points; True if it will.

    Only before the first core module is imported, with ``HELIDYN_AOT`` not ``0`` and the module of
    :func:`aot_path` built (``python -m helidyn.warm``); otherwise False and nothing changes (the
    JIT as before).  With it the compiler is off for the rest of the process (numba is never
    imported): the functions marked :func:`entry` are the module's, the other core functions plain
    Python.  For commands whose compiled work is these entry points only (``helidyn simulate``,
    ``helidyn trim``); a batch (``prange`` over vehicles) needs the JIT.
    """
    global DISABLED, _aot
    if _aot is not None:
        return True
    if DISABLED or _nb is not None or _compiled or os.environ.get("HELIDYN_AOT", "") == "0":
        return False
    path = aot_path()
    if path is None or not os.path.exists(path):
        return False
    import importlib.machinery
    import importlib.util

    try:
        loader = importlib.machinery.ExtensionFileLoader("helidyn_core", path)
        spec = importlib.util.spec_from_file_location("helidyn_core", path, loader=loader)
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
    except (ImportError, OSError):  # a module the loader refuses (another build of Python): the JIT
        return False
    _aot = module
    DISABLED = True
    return True


def entry(signature, *, serial=False):
    """Mark a compiled core function that Python code calls as an entry point of the ahead-of-time
    module, with its numba ``signature`` (C-contiguous arrays: ``float64[::1]``).

    Put above ``@njit``.  In a process on the ahead-of-time module (:func:`ahead_of_time`) the name
    becomes the module's function; otherwise the function is registered in :data:`ENTRY_POINTS`
    (for :mod:`helidyn.aot`) and returned unchanged.  ``serial``: the function is compiled with
    ``parallel=True``, which a module compiled ahead of time cannot use: it is built from the plain
    Python function, where ``prange`` is ``range``.
    """

    def wrap(f):
        name = export_name(f)
        if _aot is not None:
            return getattr(_aot, name, f)
        ENTRY_POINTS[name] = (f, signature, serial)
        return f

    return wrap


def announce_compilation(callback):
    """Have ``callback(name, seconds)`` called around every compilation numba does in this process.

    ``callback(name, None)`` as a compiled entry point (a function called from Python) starts to
    compile after a cache miss, ``callback(name, seconds)`` when it is compiled, with everything it
    calls.  A load from the cache calls nothing, so the callback speaks exactly when a user waits for
    the compiler.  ``None`` stops it.  Returns the callback it replaces (None at first).
    """
    global _on_compile, _announcer
    previous, _on_compile = _on_compile, callback
    if callback is not None and _nb is not None and _announcer is None:
        _announcer = _register_announcer()
    return previous


def _register_announcer():
    import time

    from numba.core import event

    class Announcer(event.Listener):
        depth = 0
        name = ""
        t0 = 0.0

        def on_start(self, ev):
            if self.depth == 0:
                f = ev.data["dispatcher"].py_func
                self.name = f"{f.__module__.removeprefix('helidyn.')}.{f.__qualname__}"
                self.t0 = time.perf_counter()
                if _on_compile is not None:
                    _on_compile(self.name, None)
            self.depth += 1

        def on_end(self, ev):
            self.depth -= 1
            if self.depth == 0 and _on_compile is not None:
                _on_compile(self.name, time.perf_counter() - self.t0)

    listener = Announcer()
    event.register("numba:compile", listener)
    return listener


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
        global _compiled
        if DISABLED or _load_numba() is None:
            return f
        opts = {"cache": True, "error_model": "numpy", "fastmath": {"contract", "arcp"}}
        if not nrt:
            opts["_nrt"] = False
        opts.update(kwargs)
        _compiled += 1
        return _nb.njit(**opts)(f)

    return wrap(func) if func is not None else wrap
