"""Shared fixtures and the order of the test tiers.

Tiers (folders): ``unit`` (components against closed forms and the paper), ``integration`` (trim,
linear models, runs, real time, studies in process), ``oracle`` (the independent blade-element
checks), ``acceptance`` (the command line and documentation as a user meets them, the golden file).
They run in that order (within each pytest-xdist worker: ``make test`` runs ``pytest -n auto --dist
loadfile``), and a test that starts helidyn processes (marker ``subprocess``) first gets the compiled
model into numba's on-disk cache (``warm_cache``), so the processes load it instead of compiling it.
"""

from __future__ import annotations

import pytest

from helidyn.units import FPS_PER_KT

TIERS = ("unit", "integration", "oracle", "acceptance")


def pytest_collection_modifyitems(config, items):
    def tier(item):
        parts = item.path.parts
        for i, name in enumerate(TIERS):
            if name in parts:
                return i
        return len(TIERS)

    items.sort(key=tier)  # stable: the order within a tier is the files' order


@pytest.fixture(autouse=True)
def _compiled_before_processes(request):
    """Tests that start helidyn processes (marker ``subprocess``) get the compiled model cached first."""
    if request.node.get_closest_marker("subprocess") is not None:
        request.getfixturevalue("warm_cache")


@pytest.fixture(scope="session")
def ah1g():
    """The built-in AH-1G configuration (TM-84281 Table J-1)."""
    from helidyn.config.loader import load_aircraft

    return load_aircraft()


@pytest.fixture(scope="session")
def heli(ah1g):
    """The AH-1G model, governed rotor speed (10 DOF).  Treat as read-only: copy before changing it."""
    from helidyn.model.helicopter import Helicopter

    return Helicopter(ah1g)


def _trim(heli, kt):
    from helidyn.analysis.trim import trim

    tr = trim(heli, airspeed=kt * FPS_PER_KT)
    assert tr.success, tr.message
    return tr


@pytest.fixture(scope="session")
def trim_hover(heli):
    return _trim(heli, 0.0)


@pytest.fixture(scope="session")
def trim_60kt(heli):
    return _trim(heli, 60.0)


@pytest.fixture(scope="session")
def trim_100kt(heli):
    return _trim(heli, 100.0)


@pytest.fixture(scope="session")
def warm_cache():
    """Compile every entry point of the model core once in this process (:func:`helidyn.warm.warm`), so
    the processes the tests start (CLI runs, Dask workers, interrupted runs) load them from numba's
    cache instead of each compiling them again: a fresh clone has no cache (``make test`` runs
    ``python -m helidyn.warm`` first)."""
    from helidyn.warm import warm

    warm()
    return True


@pytest.fixture
def file_size_limit():
    """``file_size_limit(bytes)``: a ``preexec_fn`` for a helidyn subprocess whose files may grow to
    ``bytes`` (as a full disk): writes past it fail with EFBIG (SIGXFSZ ignored) instead of killing it."""

    def limit(size):
        def apply():
            import resource
            import signal

            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (size, size))

        return apply

    return limit
