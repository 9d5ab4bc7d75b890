"""The numba cache is keyed by the source of the compiled core, so it can never be stale."""

import shutil
from pathlib import Path

import helidyn
from helidyn import _jit


def test_cache_directory_follows_every_source_file(tmp_path):
    """Every source file of the compiled core (helidyn._jit.CORE) names the cache; the rest does not."""
    src = Path(helidyn.__file__).parent
    copy = tmp_path / "helidyn"
    shutil.copytree(src, copy, ignore=shutil.ignore_patterns("__pycache__"))
    h0 = _jit._source_hash(copy)
    assert h0 == _jit._source_hash(src)
    # a change in the generated layout (not in the file of the compiled function) changes the key
    f = copy / "model" / "indices.py"
    f.write_text(f.read_text() + "\n# layout change\n")
    h1 = _jit._source_hash(copy)
    assert h1 != h0
    # and so does a change in the constants, the units, the integrator or the CSV text encoder
    for rel in ("constants.py", "units.py", "integrate/rk4.py", "environment/atmosphere.py", "io/csvtext.py"):
        f = copy / rel
        f.write_text(f.read_text() + "\n# change\n")
        h2 = _jit._source_hash(copy)
        assert h2 != h1, rel
        h1 = h2
    # an application module holds no compiled code: editing it keeps the compiled model
    for rel in ("cli/main.py", "io/tables.py"):
        f = copy / rel
        f.write_text(f.read_text() + "\n# change\n")
        assert _jit._source_hash(copy) == h1, rel
    if _jit.CACHE_DIR is not None:
        assert _jit.CACHE_DIR.endswith(h0)


def test_interpret_refuses_once_the_core_is_compiled():
    """``interpret()`` switches a process to the plain-Python model only before the core is imported."""
    import helidyn.model.assembly  # noqa: F401

    assert _jit.interpret() is _jit.DISABLED


def test_python_gives_the_function_behind_a_compiled_one():
    from helidyn.model.rotor.blade_constants import flap_frequency_sq

    f = _jit.python(flap_frequency_sq)
    assert not hasattr(f, "py_func") and f.__name__ == "flap_frequency_sq"
    assert _jit.python(len) is len


def test_announce_compilation_speaks_around_a_compilation():
    import pytest

    if _jit.DISABLED:
        pytest.skip("the compiled model is off")

    @_jit.njit(cache=False)  # compiled afresh in every run
    def tiny(x):
        return 2.0 * x

    calls = []
    previous = _jit.announce_compilation(lambda name, seconds: calls.append((name, seconds)))
    try:
        assert tiny(1.5) == 3.0
        assert tiny(2.5) == 5.0  # compiled already: no second announcement
    finally:
        assert _jit.announce_compilation(previous) is not None
    name = f"{__name__.removeprefix('helidyn.')}.{tiny.py_func.__qualname__}"
    assert [c[0] for c in calls] == [name, name] and calls[0][1] is None and calls[1][1] > 0.0
