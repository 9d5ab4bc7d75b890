"""Simulation runs: typed history, outputs, incremental files, interruption."""

import csv
import functools
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from helidyn import load_helicopter
from helidyn.analysis.linearize import linearize_full
from helidyn.analysis.trim import trim
from helidyn.integrate.envelope import Envelope
from helidyn.io.plots import plot_comparison
from helidyn.sim.inputs import ControlInputs, Doublet, Step
from helidyn.sim.run import linear_response
from helidyn.sim.run import simulate as _simulate
from helidyn.units import FPS_PER_KT

# These runs start from the sea-level trims of the paper: they fly far from any ground (the
# flight envelope with its ground is tested in test_envelope.py).
simulate = functools.partial(_simulate, envelope=Envelope(ground=False))


@pytest.fixture(scope="module")
def tr60():
    return trim(load_helicopter(), airspeed=60 * FPS_PER_KT)


def test_history_columns_and_outputs(tr60, tmp_path):
    inp = ControlInputs(lon=Doublet(start=0.5, amplitude=0.2, width=0.5))
    h = simulate(tr60, 3.0, inputs=inp, dt=0.01, output_dir=tmp_path, name="r")
    assert h.success and len(h.t) == 301
    for c in ("u", "q", "a1s", "omega", "u_lon", "airspeed_kt", "nz", "power_hp", "main_rotor_Z", "fuselage_M"):
        assert c in h.columns
    assert h["airspeed_kt"][0] == pytest.approx(60.0, rel=1e-9)
    assert h["nz"][0] == pytest.approx(
        np.cos(np.radians(h["theta_deg"][0])) * np.cos(np.radians(h["phi_deg"][0])), rel=1e-6
    )
    assert h["u_lon"][60] == pytest.approx(tr60.u[0] + 0.2)  # inputs are increments on the trim
    # files: CSV rows equal the array (17 significant digits), JSON metadata
    rows = list(csv.reader(open(h.csv_path)))
    assert rows[0] == list(h.columns) and len(rows) == 302
    assert np.array_equal(np.array(rows[1:], dtype=float), np.column_stack([h[c] for c in h.columns]))
    meta = json.load(open(h.json_path))
    assert meta["aircraft"] == "AH-1G" and meta["success"] and meta["dt_s"] == 0.01
    assert meta["trim"]["condition"].startswith("60.0 kt")
    # the same run twice gives the same numbers (deterministic)
    h2 = simulate(tr60, 3.0, inputs=inp, dt=0.01)
    assert np.array_equal(h.states(), h2.states())


def test_controls_clipped_to_travel(tr60):
    h = simulate(tr60, 1.0, inputs=ControlInputs(col=Step(start=0.2, amplitude=50.0)), dt=0.01)
    assert np.max(h["u_col"]) == load_helicopter().aircraft.controls.col_travel
    assert h.meta["clipped_control_samples"] == 81  # samples at t = 0.20 ... 1.00 s


def test_divergence_keeps_history_and_says_why(tr60):
    """A huge lateral step beyond the travel makes the aircraft roll over: the flight envelope stops
    it first (the rotor overspeeds); with the envelope opened wide the run goes on until the
    numbers run away, and says so.  Either way the history up to the end is kept, all finite."""
    inp = ControlInputs(lat=Step(start=0.1, amplitude=5.0))
    h = simulate(tr60, 60.0, inputs=inp, dt=0.01, clamp_to_travel=False)
    assert h.outcome == "envelope exceeded" and "rotor speed" in h.message
    wide = Envelope(
        ground=False,
        rotor_speed_min=0.0,
        rotor_speed_max=math.inf,
        airspeed_max_fps=math.inf,
        load_factor_min=-math.inf,
        load_factor_max=math.inf,
        angular_rate_max=math.inf,
    )
    d = _simulate(tr60, 60.0, inputs=inp, dt=0.01, clamp_to_travel=False, envelope=wide)
    assert d.outcome == "diverged" and "diverged" in d.message and "kept" in d.message
    assert d.t[-1] > h.t[-1]
    for r in (h, d):
        assert np.all(np.isfinite(r.states()))


def test_bad_arguments(tr60):
    with pytest.raises(ValueError, match="duration"):
        simulate(tr60, -1.0)
    with pytest.raises(ValueError, match="dt"):
        simulate(tr60, 1.0, dt=0.0)
    bad = trim(load_helicopter(), airspeed=300 * FPS_PER_KT)
    with pytest.raises(ValueError, match="failed trim"):
        simulate(bad, 1.0)


def test_linear_overlay_and_plot(tr60, tmp_path):
    inp = ControlInputs(lat=Doublet(start=0.5, amplitude=0.1, width=0.5))
    h = simulate(tr60, 3.0, inputs=inp, dt=0.01)
    lin = linear_response(linearize_full(tr60), h, inp)
    assert np.max(np.abs(lin["p"] - h["p"])) < 0.05 * np.max(np.abs(h["p"]))
    png = plot_comparison(h, lin, tmp_path / "c.png")
    assert os.path.getsize(png) > 20000


@pytest.mark.subprocess
def test_interrupting_a_long_run_leaves_a_valid_partial_csv(tmp_path):
    code = textwrap.dedent(f"""
        from helidyn.analysis.trim import trim
        from helidyn import load_helicopter
        from helidyn.sim.run import simulate
        tr = trim(load_helicopter(), airspeed=100.0, altitude=500.0)
        print("started", flush=True)
        h = simulate(tr, 3000.0, dt=0.01, output_dir={str(tmp_path)!r}, name="long", flush_every=10)
        print(h.message, flush=True)
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "started"
    time.sleep(1.5)
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=60)
    assert "interrupted at t =" in out
    rows = list(csv.reader(open(tmp_path / "long.csv")))
    assert len(rows) > 10
    width = len(rows[0])
    assert all(len(r) == width for r in rows)  # no torn last line
    t = np.array([float(r[0]) for r in rows[1:]])
    assert np.all(np.diff(t) > 0) and t[-1] < 3000.0
    meta = json.load(open(tmp_path / "long.json"))
    assert meta["success"] is False and meta["outcome"] == "interrupted" and "interrupted" in meta["message"]


def test_compiled_and_python_run_paths_agree(tr60):
    inp = ControlInputs(lon=Doublet(start=0.3, amplitude=0.3, width=0.4), ped=Step(start=1.0, amplitude=0.2))
    a = simulate(tr60, 3.0, inputs=inp, dt=0.01)
    b = simulate(tr60, 3.0, inputs=inp, dt=0.01, _force_python=True)
    assert a.columns == b.columns
    for c in a.columns:
        assert np.allclose(a[c], b[c], rtol=1e-12, atol=1e-12), c
    assert np.array_equal(a.states(), b.states())


def test_history_as_a_pandas_dataframe(tr60):
    pd = pytest.importorskip("pandas")
    h = simulate(tr60, 0.5, dt=0.01)
    df = h.to_dataframe()  # indexed by time: every other column is a column of the frame
    assert isinstance(df, pd.DataFrame) and list(df.columns) == list(h.columns[1:]) and len(df) == 51
    assert df.index.name == "t" and np.array_equal(df.index.to_numpy(), h["t"])
    assert np.array_equal(df["q"].to_numpy(), h["q"])


@pytest.mark.subprocess
def test_a_full_disk_ends_a_simulation_with_one_line(tmp_path, file_size_limit):
    """A history file that reaches a file-size limit (as a full disk): one line naming the file and
    the system's reason, exit 1; the CSV ends with its last complete block (no torn row) and the
    JSON file says the run failed and why."""
    out = tmp_path / "full"
    r = subprocess.run(
        [sys.executable, "-m", "helidyn", "simulate", "--duration", "60s", "--output", str(out), "--quiet"],
        preexec_fn=file_size_limit(10_000_000),  # the first block of 2000 rows (5 MB) fits
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 1, r.stderr
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith(f"helidyn: error: writing {out / 'simulation.csv'} failed: File too large; the run stopped")
    assert "Traceback" not in r.stderr and "Error:" not in r.stderr.replace("helidyn: error:", "")
    text = (out / "simulation.csv").read_text()
    assert text.endswith("\n")
    rows = list(csv.reader(text.splitlines()))
    assert len(rows) > 1 and all(len(row) == len(rows[0]) for row in rows)
    t = np.array([float(row[0]) for row in rows[1:]])
    assert np.all(np.diff(t) > 0) and t[-1] < 60.0
    meta = json.load(open(out / "simulation.json"))
    assert meta["outcome"] == "failed" and meta["success"] is False and "File too large" in meta["message"]
