"""Compile the model into numba's on-disk cache now: ``python -m helidyn.warm``.

The first process that calls a compiled function after an install or a change of the core compiles
it (about a minute for the model on the project's 2-core machine).  ``make run`` and ``make test``
run this module first, so that the user's first command, and every process the tests start, loads
the compiled model instead.  :func:`warm` calls each compiled entry point the commands use once, in
this process: the derivative (trims and linear models through the Python API), the compiled
simulation loop (``helidyn simulate``, the report, with and without turbulence), the CSV encoder of
the history files, the Dryden generator's own step (the real-time loop), the batch with and without
outputs (studies), and the RK4 step of the real-time loop (``helidyn fly``).  What is cached
already is loaded, not compiled again (a second or two).  Then :mod:`helidyn.aot` builds the
ahead-of-time module of the single-vehicle entry points from that cache (10-20 s, once per version
of the core), so that ``helidyn simulate`` and ``helidyn trim`` start without numba.
"""

from __future__ import annotations

import os
import sys
import time


def warm(announce=None) -> float:
    """Call every compiled entry point once; returns the seconds it took (compiling or loading).

    ``announce(name, seconds)``: called around each compilation (:func:`helidyn._jit.announce_compilation`).
    """
    t0 = time.perf_counter()
    from helidyn import _jit

    previous = _jit.announce_compilation(announce) if announce is not None else None
    try:
        import numpy as np

        from helidyn.analysis.trim import trim
        from helidyn.api import load_helicopter
        from helidyn.environment.turbulence import DrydenTurbulence
        from helidyn.integrate.batch import batch_simulate
        from helidyn.integrate.rk4 import rk4_step
        from helidyn.io.csvtext import encode_block
        from helidyn.sim.run import simulate
        from helidyn.units import FPS_PER_KT

        tr = trim(load_helicopter(), airspeed=60 * FPS_PER_KT, altitude=500.0)  # the derivative (above the ground)
        if not tr.success:  # pragma: no cover - the built-in aircraft trims at 60 kt
            raise RuntimeError(tr.message)
        simulate(tr, 0.05)  # the compiled simulation loop
        turb = DrydenTurbulence.for_aircraft(tr.helicopter.aircraft, 0.01, seed=1, severity="light")
        simulate(tr, 0.05, turbulence=turb)  # the same loop with the Dryden filters
        turb.step(100.0, 100.0)  # the generator's own step (real time, the reference loop)
        encode_block(np.zeros((2, 2)))  # the history files' CSV text
        ctl = np.repeat(tr.u[None, None, :], 3, axis=1)
        batch_simulate(tr.helicopter.prm, tr.x[None, :], ctl, 0.01)  # batch with outputs
        batch_simulate(tr.helicopter.prm, tr.x[None, :], ctl, 0.01, outputs=False)  # states only
        rk4_step(tr.helicopter.derivatives, 0.0, tr.x, tr.u, 0.01)  # the real-time loop's step
    finally:
        if announce is not None:
            _jit.announce_compilation(previous)
    return time.perf_counter() - t0


def main() -> int:
    from helidyn import _jit

    if _jit.DISABLED:
        print("helidyn: the compiled model is off (HELIDYN_NO_JIT set, or numba missing): nothing to compile")
        return 0
    from helidyn.cli.main import announcer

    seconds = warm(announcer(hint=False))
    print(f"helidyn: the compiled model is ready in {_jit.CACHE_DIR} ({seconds:.1f} s)")
    path = _jit.aot_path()
    if path is not None and os.path.exists(path) and os.environ.get("HELIDYN_AOT", "") != "0":
        print(f"helidyn: the ahead-of-time core is ready in {path}")
    elif os.environ.get("HELIDYN_AOT", "") != "0":
        from helidyn.aot import build

        t0 = time.perf_counter()
        built = build(log=lambda msg: print(f"helidyn: ahead-of-time core {msg}; the commands use the JIT"))
        if built is not None:
            print(f"helidyn: the ahead-of-time core is ready in {built} ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
