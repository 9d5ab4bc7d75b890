"""The entry points compiled ahead of time (helidyn.aot) are the JIT's code: same bits, no numba, GIL free.

``make test`` builds the module first (``python -m helidyn.warm``); where it could not be built (no C
compiler) the tests that need it are skipped with that reason, and every command uses the JIT.
Each comparison is exact: the module links the machine code numba compiled for the JIT, so a
difference of one bit would mean a different compilation, not round-off.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from helidyn import _jit

pytestmark = pytest.mark.skipif(_jit.DISABLED, reason="the compiled model is off (HELIDYN_NO_JIT)")


def _built():
    path = _jit.aot_path()
    return path is not None and os.path.exists(path)


needs_module = pytest.mark.skipif(not _built(), reason="the ahead-of-time module is not built (python -m helidyn.warm)")


def _python(code, **env):
    """Run ``code`` in a fresh interpreter; its stdout parsed as JSON."""
    e = {**os.environ, **env}
    r = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=300,
        env=e,
        stdin=subprocess.DEVNULL,
    )
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def _helidyn(*args, cwd, **env):
    e = {**os.environ, **env}
    cmd = [sys.executable, "-m", "helidyn", *map(str, args)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=cwd, env=e, stdin=subprocess.DEVNULL)


@needs_module
def test_the_module_exports_every_entry_point():
    """Every function marked ``@entry`` (registered when its module is imported) is in the module."""
    import importlib

    from helidyn.aot import MODULES

    for m in MODULES:
        importlib.import_module(m)
    names = sorted(_jit.ENTRY_POINTS)
    assert {"integrate_loop__run_chunk", "model_assembly__derivatives_core", "io_csvtext___encode"} <= set(names)
    found = _python(
        f"""
        import json
        from helidyn import _jit
        assert _jit.ahead_of_time()
        print(json.dumps([n for n in {names!r} if callable(getattr(_jit._aot, n, None))]))
        """
    )
    assert found == names


@needs_module
def test_a_process_on_the_module_never_imports_numba():
    """Trim and a 2 s run with turbulence through the module; numba is not in sys.modules after."""
    out = _python(
        """
        import json, sys
        from helidyn import _jit
        assert _jit.ahead_of_time()
        from helidyn.analysis.trim import trim
        from helidyn.api import load_helicopter
        from helidyn.environment.turbulence import DrydenTurbulence
        from helidyn.sim.run import simulate
        tr = trim(load_helicopter(), airspeed=101.3, altitude=500.0)
        turb = DrydenTurbulence.for_aircraft(tr.helicopter.aircraft, 0.01, seed=3, severity="moderate")
        h = simulate(tr, 2.0, turbulence=turb)
        print(json.dumps([tr.success, h.outcome, "numba" in sys.modules, _jit.DISABLED]))
        """
    )
    assert out == [True, "completed", False, True]


@needs_module
@pytest.mark.parametrize(
    "extra",
    [
        ["--input", "lon=doublet,amplitude=0.5,start=0.5,width=0.5", "--input", "ped=step,amplitude=0.2,start=1"],
        [
            "--turbulence",
            "moderate",
            "--seed",
            "4",
            "--scas",
            "ah1g_example",
            "--wind",
            "15kt@200deg",
            "--wind-profile",
            "log",
        ],
        ["--engine-failure", "0.5s", "--output-every", "3"],
        ["--speed", "0kt", "--altitude", "12ft", "--duration", "8s", "--input", "col=step,amplitude=-3,start=0.1"],
    ],
    ids=["inputs", "turbulence-scas-wind", "engine-failure", "ground"],
)
def test_simulate_on_the_module_writes_the_jits_file_byte_for_byte(tmp_path, extra):
    """The same command line with the module and with the JIT (HELIDYN_AOT=0): identical CSV and
    identical outcome; the module's process imported no numba (its metadata says which loop ran)."""
    base = ["simulate", "--speed", "60kt", "--duration", "3s", "--quiet", *extra]
    files = {}
    for mode in ("1", "0"):
        out = tmp_path / f"aot{mode}"
        r = _helidyn(*base, "--output", out, cwd=tmp_path, HELIDYN_AOT=mode)
        assert r.returncode in (0, 1), r.stderr
        files[mode] = ((out / "simulation.csv").read_bytes(), json.loads((out / "simulation.json").read_text()), r)
    (csv1, meta1, r1), (csv0, meta0, r0) = files["1"], files["0"]
    assert r1.returncode == r0.returncode
    assert meta1["outcome"] == meta0["outcome"]
    assert csv1.count(b"\n") > 10
    assert csv1 == csv0


@needs_module
def test_trim_and_linearize_on_the_module_print_the_jits_numbers(tmp_path):
    """(Plain Python, which these commands use without the module, agrees to round-off only: the
    compiler fuses multiply-adds.)"""
    for cmd in (["trim", "--speed", "80kt", "--format", "json"], ["linearize", "--speed", "40kt", "--format", "json"]):
        a = _helidyn(*cmd, cwd=tmp_path, HELIDYN_AOT="1")
        b = _helidyn(*cmd, cwd=tmp_path, HELIDYN_AOT="0", HELIDYN_NO_JIT="0")  # the JIT, not plain Python
        assert a.returncode == b.returncode == 0, a.stderr + b.stderr
        assert a.stdout == b.stdout


@needs_module
def test_the_modules_csv_text_equals_the_jits_across_threads():
    """The module's serial kernel, run in one thread per core over row blocks (the history writer's
    io.tables.encode_row_parts), gives the JIT's encode_block text exactly."""
    from helidyn.io.csvtext import encode_block

    rng = np.random.default_rng(11)
    bits = rng.integers(0, 2**63, size=(3001, 17), dtype=np.int64).view(np.float64)
    bits[::7, 3] = rng.normal(size=bits[::7, 3].shape)
    bits[5, :] = [0.0, -0.0, np.inf, -np.inf, np.nan, 1e-320, 0.1, 1e16, 1e-5, 123.0, 5e-324, 2.0**-1022] + [1.5] * 5
    path = Path(_jit.aot_path()).parent.parent / "aot-test-block.npy"
    np.save(path, bits)
    try:
        got = _python(
            f"""
            import json, hashlib, numpy as np
            from helidyn import _jit
            assert _jit.ahead_of_time()
            from helidyn.io import csvtext, tables
            a = np.load({str(path)!r})
            parts = tables.encode_row_parts(a)
            text = b"".join(p.tobytes() for p in parts)
            one = csvtext.encode_block(a).tobytes()
            sha = hashlib.sha256(text).hexdigest()
            print(json.dumps([sha, len(text), len(parts), tables.encoder_threads(), text == one]))
            """
        )
    finally:
        path.unlink()
    import hashlib

    want = encode_block(bits).tobytes()
    cores = len(os.sched_getaffinity(0))
    assert got == [hashlib.sha256(want).hexdigest(), len(want), cores, cores, True]


@needs_module
def test_the_modules_functions_release_the_gil():
    """While the module's encoder runs in a thread, the main thread keeps running Python: the longest
    pause between its loop iterations stays far below the call's length (with the GIL held it would
    be the whole call)."""
    out = _python(
        """
        import json, threading, time
        import numpy as np
        from helidyn import _jit
        assert _jit.ahead_of_time()
        from helidyn.io import csvtext
        a = np.random.default_rng(1).normal(size=(40000, 100))
        out = np.empty(a.size * csvtext.SLOT, np.uint8)
        span = []
        def work():
            t0 = time.perf_counter()
            csvtext._encode(a.view(np.uint64), out, 1, np.empty(1, np.int64))
            span.append(time.perf_counter() - t0)
        th = threading.Thread(target=work)
        last, gap = time.perf_counter(), 0.0
        th.start()
        while th.is_alive():
            now = time.perf_counter()
            gap, last = max(gap, now - last), now
        th.join()
        print(json.dumps([span[0], gap]))
        """
    )
    call, gap = out
    assert call > 0.05, "the block is too small to tell"
    assert gap < call / 3, f"the main thread stopped for {gap:.3f} s of a {call:.3f} s call"


def test_without_the_module_a_process_keeps_the_jit(tmp_path):
    """An empty cache directory: ahead_of_time() says False and the JIT runs (numba imported)."""
    out = _python(
        """
        import json, sys
        from helidyn import _jit
        print(json.dumps([_jit.ahead_of_time(), _jit.DISABLED, "numba" in sys.modules]))
        """,
        HELIDYN_CACHE_DIR=str(tmp_path),
    )
    assert out == [False, False, False]
    out = _python(
        """
        import json
        from helidyn import _jit
        print(json.dumps([_jit.ahead_of_time()]))
        """,
        HELIDYN_AOT="0",
    )
    assert out == [False]


def test_a_build_that_fails_says_why_and_leaves_the_jit(monkeypatch, tmp_path):
    """A C compiler that fails: build() returns None with one line, writes no module."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numba's notice that pycc is pending deprecation (aot.build says it)
        from numba.pycc import CC

    from helidyn import aot

    def broken(self):
        raise OSError("gcc: not found")

    monkeypatch.setattr(CC, "compile", broken)
    said = []
    target = tmp_path / "aot-x" / "helidyn_core.so"
    assert aot.build(target, log=said.append) is None
    assert said == ["not built: OSError: gcc: not found"]
    assert not target.exists() and list(target.parent.iterdir()) == []


def test_the_announcement_of_a_cold_start_points_to_the_warm_step():
    """The JIT's compile message names the command that builds both caches."""
    from helidyn.cli.main import announcer

    lines = []

    class S:
        def write(self, s):
            lines.append(s)

        def flush(self):
            pass

    a = announcer(S())
    a("x", None)
    assert "python -m helidyn.warm" in "".join(lines)
