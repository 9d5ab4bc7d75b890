"""Every run through the compiled loop (helidyn.integrate.loop): the same numbers as the reference
loop in Python, with turbulence, wind profiles and events; output rate, columns, files and memory."""

import functools

import numpy as np
import pytest

from helidyn.environment.turbulence import DrydenTurbulence
from helidyn.environment.wind import WindProfile
from helidyn.integrate.envelope import Envelope
from helidyn.sim.events import scas_switch, turbulence_switch
from helidyn.sim.inputs import ControlInputs, Doublet, Sweep
from helidyn.sim.output import read_history_file, select_columns
from helidyn.sim.run import simulate as _simulate

# These runs start from the sea-level trims of the paper: they fly far from any ground (the
# flight envelope with its ground is tested in test_envelope.py).
simulate = functools.partial(_simulate, envelope=Envelope(ground=False))


def _turbulence(heli, seed=7, **kw):
    kw.setdefault("severity", "moderate")
    return DrydenTurbulence.for_aircraft(heli.aircraft, 0.01, seed=seed, **kw)


def _same(a, b):
    assert a.columns == b.columns and len(a.t) == len(b.t)
    for c in a.columns:
        assert np.array_equal(a[c], b[c]), c


INPUTS = ControlInputs(lon=Doublet(start=0.5, amplitude=0.4, width=0.5), ped=Sweep(0.2, 0.3, 0.2, 2.0, 2.5))


def test_turbulence_log_wind_and_events_agree_with_the_reference_loop(trim_60kt, heli):
    """Bit for bit: gusts drawn at the speed relative to the mean air, a log wind profile evaluated at
    the height above ground each step, SCAS and turbulence switched during the run."""
    events = [turbulence_switch(0.8, False), scas_switch(1.0, True), turbulence_switch(1.6, True)]
    wind = WindProfile(25.0, 300.0, log_profile=True)
    kw = dict(inputs=INPUTS, wind=wind, events=events, ground_elevation=-40.0)
    ta, tb = _turbulence(heli), _turbulence(heli)
    a = simulate(trim_60kt, 3.0, turbulence=ta, **kw)
    b = simulate(trim_60kt, 3.0, turbulence=tb, _force_python=True, **kw)
    assert a.meta["loop"] == "compiled" and b.meta["loop"] == "python (reference)"
    assert a.success and b.success
    _same(a, b)
    g = a["w_g"]
    assert np.all(g[(a.t > 0.81) & (a.t < 1.6)] == 0.0) and np.std(g[a.t > 1.7]) > 0.0  # switched off, then on
    # the generator is left where the reference leaves it: the next gusts are the same
    assert ta.n_steps == tb.n_steps and np.array_equal(ta.state, tb.state)
    assert np.array_equal(ta.run(50, 90.0, 300.0), tb.run(50, 90.0, 300.0))


def test_constant_wind_and_fixed_turbulence_intensities_agree(trim_60kt, heli):
    wind = WindProfile(15.0, 45.0)
    mk = dict(sigmas=(3.0, 4.0, 2.0), scale_lengths=(600.0, 500.0, 300.0), stationary_start=False)
    a = simulate(trim_60kt, 1.5, inputs=INPUTS, wind=wind, turbulence=_turbulence(heli, 3, **mk))
    b = simulate(trim_60kt, 1.5, inputs=INPUTS, wind=wind, turbulence=_turbulence(heli, 3, **mk), _force_python=True)
    _same(a, b)
    assert a.meta["loop"] == "compiled"


def test_python_callables_still_run_on_the_reference_loop(trim_60kt):
    """A wind or event given as a plain function cannot be compiled: the reference loop runs it."""

    def wind(h):
        return np.array([0.0, -10.0, 0.0])

    fired = []
    a = simulate(trim_60kt, 0.5, wind=wind, events=[(0.2, lambda ctx: fired.append(ctx.t))])
    assert a.meta["loop"] == "python (reference)" and fired == [pytest.approx(0.2)]
    b = simulate(trim_60kt, 0.5, wind=WindProfile(10.0, 90.0))
    assert b.meta["loop"] == "compiled"
    assert np.allclose(a.states(), b.states(), rtol=1e-12, atol=1e-12)


def test_output_rate_and_columns_take_rows_and_columns_of_the_full_history(trim_60kt, heli):
    full = simulate(trim_60kt, 2.0, inputs=INPUTS, turbulence=_turbulence(heli))
    every = simulate(trim_60kt, 2.0, inputs=INPUTS, turbulence=_turbulence(heli), output_every=7)
    k = np.r_[np.arange(0, 201, 7), 200]
    assert np.array_equal(every.t, full.t[k])
    for c in full.columns:
        assert np.array_equal(every[c], full[c][k]), c
    rate = simulate(trim_60kt, 2.0, inputs=INPUTS, output_rate_hz=20.0, columns="states,airspeed_kt")
    assert rate.columns == select_columns(["states", "airspeed_kt"])
    assert np.array_equal(rate.t, full.t[::5])
    assert np.array_equal(rate["q"], simulate(trim_60kt, 2.0, inputs=INPUTS)["q"][::5])
    with pytest.raises(ValueError, match="whole steps"):
        simulate(trim_60kt, 1.0, output_rate_hz=30.0)
    with pytest.raises(ValueError, match="unknown column 'speed'"):
        simulate(trim_60kt, 1.0, columns="t,speed")
    with pytest.raises(ValueError, match="output_every"):
        simulate(trim_60kt, 1.0, output_every=0)


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_files_hold_exactly_the_history(trim_60kt, heli, tmp_path, fmt):
    """The file written a block at a time reads back to the same doubles; a run not kept in memory
    reads its file when asked."""
    if fmt == "parquet":
        pytest.importorskip("pyarrow")
    kw = dict(inputs=INPUTS, turbulence=None, output_dir=tmp_path, output_format=fmt, flush_every=1)
    a = simulate(trim_60kt, 2.0, name="mem", **kw)  # 40-step blocks: many blocks
    assert a.in_memory and a.output_path.endswith(f"mem.{fmt}")
    back = read_history_file(a.output_path)
    assert back.dtype.names == a.columns
    for c in a.columns:
        assert np.array_equal(back[c], a[c]), c
    b = simulate(trim_60kt, 2.0, name="file", in_memory=False, **kw)
    assert not b.in_memory and b.meta["rows"] == 201
    for c in a.columns:
        assert np.array_equal(b[c], a[c]), c
    assert b.in_memory  # loaded once asked


def test_a_streamed_run_above_the_memory_limit_keeps_no_rows(trim_60kt, tmp_path, monkeypatch):
    """Above the in-memory limit a run streamed to a file keeps no rows (its memory does not grow with
    its length: bench/run.py measures a 10-hour run); without a file every row is kept."""
    import helidyn.sim.output as output

    monkeypatch.setattr(output, "IN_MEMORY_LIMIT_VALUES", 10_000)
    kept = []
    real_add = output.HistorySink.add

    def add(self, *a):
        real_add(self, *a)
        kept.append(len(self._blocks))

    monkeypatch.setattr(output.HistorySink, "add", add)
    h = simulate(trim_60kt, 3.0, output_dir=tmp_path, flush_every=1)  # 301 rows x 132 columns > 10,000
    assert h.success and not h.in_memory and max(kept) == 0 and len(kept) > 5
    assert len(h.t) == 301
    assert simulate(trim_60kt, 3.0).in_memory


def test_gust_statistics_on_the_compiled_path(trim_60kt, heli):
    """The gusts the compiled loop feeds the model have the intensities they are given.

    Fixed intensities (3, 4, 2 ft/s) and short scale lengths (100, 80, 60 ft): at ~100 ft/s the
    correlation times are ~1 s, so 400 s hold ~400 independent samples of u_g and the variance
    estimate has a relative standard deviation of about sqrt(2/400) = 7 %; the bound is 4.5 of
    those (tests/unit/test_turbulence.py sizes its checks the same way; the seed is fixed).
    """
    from helidyn import load_helicopter
    from helidyn.analysis.trim import trim

    # with the example SCAS the aircraft holds its flight for the 400 s (the bare AH-1G drifts off
    # until its rotor overspeeds after about 280 s, which the flight envelope stops)
    stabilized = load_helicopter(scas="ah1g_example")
    tr = trim(stabilized, airspeed=trim_60kt.condition.airspeed)
    sig = (3.0, 4.0, 2.0)
    turb = _turbulence(heli, 5, sigmas=sig, scale_lengths=(100.0, 80.0, 60.0))
    h = simulate(tr, 400.0, turbulence=turb, columns="gusts,airspeed_kt", output_every=2)
    assert h.meta["loop"] == "compiled" and h.outcome == "completed"
    for name, s in zip(("u_g", "v_g", "w_g"), sig, strict=True):
        var = np.mean(h[name] ** 2)
        assert abs(var / s**2 - 1.0) < 4.5 * np.sqrt(2 / 400), name
