"""Tests for helidyn.sim.inputs: shapes, timing, the sweep's frequency law, composition, CSV, errors."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from helidyn.sim.inputs import (
    ControlInputs,
    CsvInput,
    Doublet,
    MultiStep,
    Pulse,
    Ramp,
    Scaled,
    Step,
    Sum,
    Sweep,
)

# np.trapezoid is numpy >= 2.0; the project also supports numpy 1.24+, where it is np.trapz.
_trapezoid = getattr(np, "trapezoid", None) or np.trapz


# --- basic shapes ------------------------------------------------------------------


def test_step():
    s = Step(start=1.0, amplitude=-0.75)
    assert s(0.999) == 0.0 and s(1.0) == -0.75 and s(100.0) == -0.75
    assert (s.start, s.amplitude, s.duration, s.end_time) == (1.0, -0.75, 0.0, 1.0)


def test_pulse_half_open_and_timing():
    p = Pulse(start=2.0, amplitude=1.5, width=0.5)
    t = np.array([1.99, 2.0, 2.25, 2.4999, 2.5, 3.0])
    assert p(t).tolist() == [0.0, 1.5, 1.5, 1.5, 0.0, 0.0]
    assert (p.duration, p.end_time) == (0.5, 2.5)


def test_doublet_shape_and_zero_mean():
    d = Doublet(start=1.0, amplitude=0.4, width=0.8)
    assert d([0.9, 1.0, 1.79, 1.8, 2.59, 2.6, 5.0]).tolist() == [0.0, 0.4, 0.4, -0.4, -0.4, 0.0, 0.0]
    assert (d.duration, d.end_time, d.width) == (1.6, 2.6, 0.8)
    t = np.linspace(0.0, 4.0, 400_001)
    assert _trapezoid(d(t), t) == pytest.approx(0.0, abs=1e-5)  # net displacement zero


def test_3211_segments():
    m = MultiStep(start=1.0, amplitude=2.0, dt=0.5)  # default pattern 3-2-1-1
    # Segment boundaries at 1.0, 2.5, 3.5, 4.0, 4.5 s; signs + - + -.
    probes = {0.99: 0, 1.0: 2, 2.49: 2, 2.5: -2, 3.49: -2, 3.5: 2, 3.99: 2, 4.0: -2, 4.49: -2, 4.5: 0, 9: 0}
    for t, v in probes.items():
        assert m(t) == v, t
    assert (m.duration, m.end_time, m.pattern) == (3.5, 4.5, (3.0, 2.0, 1.0, 1.0))
    t = np.linspace(0.0, 6.0, 600_001)
    assert _trapezoid(m(t), t) == pytest.approx(2.0 * 0.5 * (3 - 2 + 1 - 1), abs=1e-4)


def test_multistep_custom_pattern():
    m = MultiStep(start=0.0, amplitude=1.0, dt=1.0, pattern=(1, 2))
    assert m([0.5, 1.5, 2.5, 3.5]).tolist() == [1.0, -1.0, -1.0, 0.0]


def test_ramp():
    r = Ramp(start=1.0, amplitude=3.0, duration=2.0)
    assert r([0.0, 1.0, 1.5, 2.0, 3.0, 10.0]).tolist() == [0.0, 0.0, 0.75, 1.5, 3.0, 3.0]
    assert (r.duration, r.end_time) == (2.0, 3.0)


def test_percent_of_travel():
    assert Step(0.0, 10.0, percent_of=12.0).amplitude == pytest.approx(1.2)
    assert Doublet(0.0, -25.0, 1.0, percent_of=8.0)(0.5) == pytest.approx(-2.0)
    assert Sweep(0.0, 50.0, 0.1, 1.0, 10.0, percent_of=6.0).amplitude == pytest.approx(3.0)


def test_scalar_and_array_evaluation():
    p = Pulse(0.0, 1.0, 1.0)
    assert type(p(0.5)) is float and type(p(np.float64(0.5))) is float
    grid = np.zeros((3, 2)) + 0.5
    assert p(grid).shape == (3, 2)
    assert isinstance(p([0.0, 2.0]), np.ndarray)
    with pytest.raises(ValueError, match="finite"):
        p(float("nan"))


# --- sweep ---------------------------------------------------------------------------

F0, F1, T, START = 0.5, 5.0, 20.0, 2.0


def _zero_crossings(t, x):
    i = np.nonzero(x[:-1] * x[1:] < 0)[0]
    return t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])  # linear interpolation


def test_sweep_frequency_from_zero_crossings():
    sw = Sweep(start=START, amplitude=0.8, f0=F0, f1=F1, duration=T)
    t = np.arange(START, START + T, 1e-4)
    tz = _zero_crossings(t, sw(t))
    # phi(T) = 2 pi f0 T (k - 1) / ln k; one zero crossing per pi of phase after phi = 0.
    k = F1 / F0
    assert tz.size == math.floor(2 * F0 * T * (k - 1) / math.log(k))

    # Successive crossings are half a period apart: f ~ 1 / (2 dt) at the midpoint.
    tau_mid = 0.5 * (tz[1:] + tz[:-1]) - START
    f_est = 0.5 / np.diff(tz)
    # The first and last half-cycles match f0 k^(tau/T) locally.
    for j in (0, -1):
        assert f_est[j] == pytest.approx(F0 * k ** (tau_mid[j] / T), rel=2e-3)
    # Logarithmic sweep: log f is linear in time, and extrapolates to f0 at the start and f1 at the end.
    slope, intercept = np.polyfit(tau_mid, np.log(f_est), 1)
    assert math.exp(intercept) == pytest.approx(F0, rel=5e-3)
    assert math.exp(intercept + slope * T) == pytest.approx(F1, rel=5e-3)
    assert np.max(np.abs(np.log(f_est) - (intercept + slope * tau_mid))) < 5e-3
    # A linear chirp over the same band would fail this: its midpoint frequency is 2.75 Hz,
    # the log sweep's is sqrt(f0 f1) = 1.58 Hz.
    assert np.interp(T / 2, tau_mid, f_est) == pytest.approx(math.sqrt(F0 * F1), rel=5e-3)


def test_sweep_phase_derivative_and_reported_frequency():
    sw = Sweep(start=START, amplitude=1.0, f0=F0, f1=F1, duration=T)
    t = np.linspace(START, START + T, 200_001)
    f_num = np.gradient(sw.phase(t), t) / (2 * np.pi)
    assert f_num[1] == pytest.approx(F0, rel=1e-3)
    assert f_num[-2] == pytest.approx(F1, rel=1e-3)
    np.testing.assert_allclose(f_num[1:-1], sw.instantaneous_frequency(t[1:-1]), rtol=1e-6)
    assert math.isnan(sw.instantaneous_frequency(START - 1.0))


def test_sweep_waveform_and_limits():
    sw = Sweep(start=START, amplitude=0.8, f0=F0, f1=F1, duration=T)
    t = np.linspace(START - 1.0, START + T + 1.0, 50_001)
    tau = t - START
    k = F1 / F0
    phi = 2 * np.pi * F0 * T / np.log(k) * (k ** (tau / T) - 1)
    expected = np.where((tau >= 0) & (tau <= T), 0.8 * np.sin(phi), 0.0)
    np.testing.assert_allclose(sw(t), expected, atol=1e-9)
    assert (sw.duration, sw.end_time) == (T, START + T)
    assert 0.79 < np.max(np.abs(sw(t))) <= 0.8


def test_sweep_fade_in_and_out():
    fade = 2.0
    sw = Sweep(start=0.0, amplitude=1.0, f0=1.0, f1=4.0, duration=10.0, fade=fade)
    raw = Sweep(start=0.0, amplitude=1.0, f0=1.0, f1=4.0, duration=10.0)
    t = np.linspace(0.0, 10.0, 100_001)
    x, x_raw = sw(t), raw(t)
    rise = 0.5 * (1 - np.cos(np.pi * np.clip(t / fade, 0, 1)))
    fall = 0.5 * (1 - np.cos(np.pi * np.clip((10.0 - t) / fade, 0, 1)))
    np.testing.assert_allclose(x, rise * fall * x_raw, atol=1e-12)
    early = t < fade / 4
    assert np.max(np.abs(x[early])) <= 0.5 * (1 - math.cos(math.pi / 4)) + 1e-12  # about 0.146
    assert np.max(np.abs(x_raw[early])) > 0.99  # without the fade the first peak is full size
    middle = (t > fade) & (t < 10.0 - fade)
    assert np.max(np.abs(x[middle])) > 0.99
    assert x[-1] == 0.0 and sw(10.0 + 1e-9) == 0.0
    assert np.max(np.abs(x[t > 10.0 - fade / 4])) <= 0.147  # fades out, no jump at the end


# --- composition ---------------------------------------------------------------------


def test_sum_and_scale():
    a = Step(1.0, 2.0)
    b = Pulse(0.5, 1.0, 1.0)
    c = Doublet(3.0, 0.5, 1.0)
    t = np.linspace(0.0, 6.0, 601)
    s = a + b
    assert isinstance(s, Sum)
    np.testing.assert_array_equal(s(t), a(t) + b(t))
    assert (s.start, s.end_time, s.duration, s.amplitude) == (0.5, 1.5, 1.0, 3.0)
    three = s + c
    assert len(three.terms) == 3 and three.end_time == 5.0  # nested sums flattened
    np.testing.assert_array_equal(sum([a, b, c])(t), a(t) + b(t) + c(t))

    k = 2.5 * c
    assert isinstance(k, Scaled) and (c * 2.5)(3.5) == k(3.5) == 1.25
    assert (k.start, k.end_time, k.amplitude) == (3.0, 5.0, 1.25)
    np.testing.assert_array_equal((-c)(t), -c(t))
    np.testing.assert_array_equal((a - b)(t), a(t) - b(t))
    assert (0.5 * (4.0 * c)).factor == 2.0  # nested scaling collapses
    np.testing.assert_allclose((0.5 * (4.0 * c))(t), 2.0 * c(t))


def test_composition_type_errors():
    with pytest.raises(TypeError):
        Step(0.0, 1.0) + 1.0
    with pytest.raises(TypeError):
        Step(0.0, 1.0) * "2"
    with pytest.raises(ValueError, match="factor"):
        Step(0.0, 1.0) * float("nan")


# --- CSV ---------------------------------------------------------------------------


def test_csv_round_trip(tmp_path):
    original = Doublet(1.0, 0.5, 0.4) + Ramp(0.0, -0.25, 3.0) + Sweep(0.5, 0.2, 0.5, 2.0, 2.0, fade=0.2)
    times = np.linspace(0.0, 4.0, 161)
    path = tmp_path / "input.csv"
    original.to_csv(path, times)
    assert path.read_text().splitlines()[0] == "time_s,value_in"
    back = CsvInput(path)
    np.testing.assert_array_equal(back(times), original(times))  # exact at the samples
    mid = 0.5 * (times[:-1] + times[1:])
    np.testing.assert_allclose(back(mid), 0.5 * (original(times[:-1]) + original(times[1:])), atol=1e-15)
    assert (back.start, back.end_time, back.duration) == (0.0, 4.0, 4.0)


def test_csv_interpolation_hold_and_shift(tmp_path):
    path = tmp_path / "manual.csv"
    path.write_text("# pilot input\n\nt,v\n0,0\n1,2\n3,-2\n")
    c = CsvInput(path)
    assert c([-1.0, 0.0, 0.5, 1.0, 2.0, 2.5, 3.0, 10.0]).tolist() == [0, 0, 1, 2, 0, -1, -2, -2]
    assert c.amplitude == 2.0 and c.duration == 3.0
    shifted = CsvInput(path, start=5.0)
    assert (shifted.start, shifted.end_time) == (5.0, 8.0)
    assert shifted(5.5) == 1.0 and shifted(0.0) == 0.0 and shifted(9.0) == -2.0
    assert CsvInput(path, scale=0.5)(1.0) == 1.0
    assert CsvInput(path, percent_of=10.0)(1.0) == pytest.approx(0.2)  # 2 % of 10 in


def test_csv_columns_by_name_and_dialect(tmp_path):
    path = tmp_path / "multi.csv"
    path.write_text("\ufefftime; col; lon\n0; 9; 1.0\n2; 9; 3.0\n", encoding="utf-8")
    c = CsvInput(path, "time", "lon", delimiter=";")
    assert c(1.0) == 2.0
    assert CsvInput(path, 0, 2, delimiter=";")(1.0) == 2.0
    headerless = tmp_path / "plain.csv"
    headerless.write_text("0.0,1.0\n")
    assert CsvInput(headerless)([-5.0, 5.0]).tolist() == [1.0, 1.0]  # one row: held constant


@pytest.mark.parametrize(
    "content,pattern",
    [
        ("", "is empty"),
        ("# only a comment\n\n", "is empty"),
        ("time,value\n", "header but no data rows"),
        ("0,0\n1,abc\n", r"line 2: value 'abc' is not a number"),
        ("0,0\nx1,1\n", r"line 2: time 'x1' is not a number"),
        ("0,0\n1,nan\n", r"line 2: value 'nan' is not finite"),
        ("0,0\n2,1\n1,2\n", r"line 3: time 1\.0 s does not increase past 2\.0 s \(line 2\)"),
        ("0,0\n1,1\n1,2\n", r"line 3: time 1\.0 s does not increase"),
        ("0,0\n1\n", r"line 2: has 1 column\(s\); the value column 1 is missing"),
    ],
)
def test_csv_errors(tmp_path, content, pattern):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(ValueError, match=re.escape(repr(str(path))) + ".*" + pattern):
        CsvInput(path)


def test_csv_file_and_column_errors(tmp_path):
    missing = tmp_path / "nope.csv"
    with pytest.raises(ValueError, match=re.escape(repr(str(missing))) + " does not exist"):
        CsvInput(missing)
    with pytest.raises(ValueError, match="is a directory"):
        CsvInput(tmp_path)
    path = tmp_path / "named.csv"
    path.write_text("time,lon\n0,1\n")
    with pytest.raises(ValueError, match=r"value_column = 'ped' is not a column; the header has \['time', 'lon'\]"):
        CsvInput(path, "time", "ped")
    plain = tmp_path / "plain.csv"
    plain.write_text("0,1\n")
    with pytest.raises(ValueError, match="no header row"):
        CsvInput(plain, "time", "lon")
    with pytest.raises(ValueError, match="same column"):
        CsvInput(plain, 1, 1)
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(ValueError, match="cannot be read"):
        CsvInput(binary)


def test_to_csv_rejects_bad_times(tmp_path):
    with pytest.raises(ValueError, match="strictly increasing"):
        Step(0.0, 1.0).to_csv(tmp_path / "x.csv", [0.0, 1.0, 1.0])


# --- parameter validation ------------------------------------------------------------


@pytest.mark.parametrize(
    "make,pattern",
    [
        (lambda: Pulse(0.0, 1.0, -1.0), r"Pulse: width = -1\.0 is invalid; width must be a finite number > 0 \(s\)"),
        (lambda: Pulse(0.0, 1.0, 0.0), r"Pulse: width = 0\.0"),
        (lambda: Doublet(0.0, 1.0, float("inf")), r"width = inf"),
        (lambda: Step(float("nan"), 1.0), r"Step: start = nan is invalid"),
        (lambda: Step(0.0, float("nan")), r"Step: amplitude = nan is invalid; amplitude must be a finite number"),
        (lambda: Step(0.0, True), r"amplitude = True"),
        (lambda: Step(0.0, "1"), r"amplitude = '1'"),
        (lambda: Ramp(0.0, 1.0, 0.0), r"Ramp: duration = 0\.0 is invalid; duration must be a finite number > 0"),
        (lambda: Ramp(0.0, 1.0, -2.0), r"Ramp: duration = -2\.0"),
        (lambda: MultiStep(0.0, 1.0, 0.5, (3, 0, 1)), r"MultiStep: pattern\[1\] = 0 is invalid"),
        (lambda: MultiStep(0.0, 1.0, 0.5, ()), r"pattern needs at least one step"),
        (lambda: MultiStep(0.0, 1.0, -0.5), r"MultiStep: dt = -0\.5"),
        (lambda: Sweep(0.0, 1.0, 2.0, 2.0, 10.0), r"Sweep: f1 = 2\.0 is invalid; f1 must be greater than f0 = 2\.0"),
        (lambda: Sweep(0.0, 1.0, 2.0, 1.0, 10.0), r"Sweep: f1 = 1\.0 is invalid"),
        (
            lambda: Sweep(0.0, 1.0, 0.0, 1.0, 10.0),
            r"Sweep: f0 = 0\.0 is invalid; f0 must be a finite number > 0 \(Hz\)",
        ),
        (lambda: Sweep(0.0, 1.0, 0.1, 1.0, -10.0), r"Sweep: duration = -10\.0"),
        (
            lambda: Sweep(0.0, 1.0, 0.1, 1.0, 10.0, fade=6.0),
            r"Sweep: fade = 6\.0 is invalid; fade must be <= duration/2 = 5\.0",
        ),
        (lambda: Sweep(0.0, 1.0, 0.1, 1.0, 10.0, fade=-1.0), r"Sweep: fade = -1\.0"),
        (lambda: Step(0.0, 10.0, percent_of=0.0), r"Step: percent_of = 0\.0 is invalid"),
        (lambda: Sum(), r"Sum needs at least one Input"),
    ],
)
def test_invalid_parameters(make, pattern):
    with pytest.raises(ValueError, match=pattern):
        make()


# --- four-control container ----------------------------------------------------------


def test_control_inputs():
    lon = Step(0.0, 1.0)
    ped = Doublet(1.0, 0.5, 1.0)
    ci = ControlInputs(lon=lon, ped=ped)
    assert ci(1.5).tolist() == [1.0, 0.0, 0.0, 0.5]  # order lon, col, lat, ped
    assert ci(2.5).tolist() == [1.0, 0.0, 0.0, -0.5]
    t = np.linspace(0.0, 4.0, 9)
    out = ci(t)
    assert out.shape == (4, 9)
    np.testing.assert_array_equal(out[0], lon(t))
    np.testing.assert_array_equal(out[3], ped(t))
    assert not out[1].any() and not out[2].any()
    assert ci.end_time == 3.0 and ci["ped"] is ped and ci.lon is lon and ci.col is None
    assert ControlInputs().end_time == 0.0 and ControlInputs()(1.0).tolist() == [0.0] * 4
    with pytest.raises(ValueError, match="lon = 3.0 is invalid"):
        ControlInputs(lon=3.0)
    with pytest.raises(KeyError, match="yaw"):
        ci["yaw"]


# ---- the written form of inputs (helidyn.sim.inputs.spec), as the CLI and studies give them
TRAVEL = {"lon": 10.0, "col": 9.0, "lat": 10.0, "ped": 5.4}


def test_written_inputs_take_their_own_units():
    from helidyn.sim.inputs.spec import parse_control_input

    ctl, inp = parse_control_input("lon=doublet,amplitude=0.5in,start=1s,width=1s", TRAVEL)
    assert ctl == "lon" and (inp.start, inp.amplitude, inp.width) == (1.0, 0.5, 1.0)
    _, sw = parse_control_input("lat=sweep,amplitude=0.2,f0=0.1Hz,f1=2Hz,duration=10s,start=1", TRAVEL)
    assert (sw.f0, sw.f1, sw.duration) == (0.1, 2.0, 10.0)
    _, st = parse_control_input("col=step,amplitude=-100%,start=1", TRAVEL)
    assert st.amplitude == -9.0  # percent of the collective's full travel
    _, st = parse_control_input("lon=step,amplitude=1e-1,start=.5", TRAVEL)
    assert (st.start, st.amplitude) == (0.5, 0.1)


@pytest.mark.parametrize(
    "text, message",
    [
        ("lon=doublet,amplitude=0.5Hz,start=1,width=1", "unit 'Hz' not allowed; the unit of amplitude is in"),
        ("lon=sweep,amplitude=0.2,f0=1s,f1=2Hz,duration=10", "f0='1s': unit 's' not allowed; the unit of f0 is Hz"),
        ("lon=step,amplitude=0.5,start=2in", "start='2in': unit 'in' not allowed; the unit of start is s"),
        ("lon=", "no input kind after lon=; kinds are step, pulse, doublet"),
        ("lon=doublet,amplitude=abc%,start=1,width=1", "amplitude = 'abc%': write a number in inches or a percentage"),
        ("yaw=step,amplitude=1,start=1", "control 'yaw' is not one of lon, col, lat, ped"),
        ("lon=wobble,amplitude=1", "input kind 'wobble' is not one of step, pulse, doublet"),
        ("lon=step,amplitude", "'amplitude' is not key=value"),
    ],
)
def test_written_inputs_refuse_with_one_clear_line(text, message):
    from helidyn.sim.inputs.spec import parse_control_input

    with pytest.raises(ValueError) as e:
        parse_control_input(text, TRAVEL)
    assert message in str(e.value) and "\n" not in str(e.value)


@pytest.mark.parametrize(
    "text, message",
    [
        # every time and frequency parameter refuses the other quantities' units (a frequency is not a length)
        (
            "lon=step,amplitude=1,start=1Hz",
            "start='1Hz': unit 'Hz' not allowed; the unit of start is s (e.g. start=1s)",
        ),
        (
            "lon=pulse,amplitude=1,start=1,width=2in",
            "width='2in': unit 'in' not allowed; the unit of width is s (e.g. width=1s)",
        ),
        ("lon=3211,amplitude=1,start=1,dt=1Hz", "dt='1Hz': unit 'Hz' not allowed; the unit of dt is s (e.g. dt=1s)"),
        (
            "lon=ramp,amplitude=1s,start=1,duration=2",
            "amplitude='1s': unit 's' not allowed; the unit of amplitude is in (e.g. amplitude=1in)",
        ),
        (
            "lon=ramp,amplitude=1,start=1,duration=2ft",
            "duration='2ft': unit 'ft' not allowed; the unit of duration is s (e.g. duration=1s)",
        ),
        (
            "lon=sweep,amplitude=1,f0=1,f1=2kt,duration=5",
            "f1='2kt': unit 'kt' not allowed; the unit of f1 is Hz (e.g. f1=1Hz)",
        ),
        (
            "lon=sweep,amplitude=1,f0=1,f1=2,duration=5,fade=1Hz",
            "fade='1Hz': unit 'Hz' not allowed; the unit of fade is s (e.g. fade=1s)",
        ),
        # parameters by name: unknown or missing ones are named, with what the kind takes
        ("lon=step,start=1,amplitude=1,foo=2", "step input: unknown parameter 'foo'; allowed: start, amplitude"),
        ("lon=step,start=1,amplitude=1,=2", "step input: unknown parameter ''; allowed: start, amplitude"),
        (
            "lon=step,start=1,amplitude=1,percent_of=3",
            "step input: unknown parameter 'percent_of'; allowed: start, amplitude",
        ),
        (
            "lon=doublet,amplitude=1",
            "doublet input: missing start, width; a doublet input needs start, amplitude, width",
        ),
        (
            "lon=sweep,amplitude=1,f0=1,f1=2,start=0",
            "sweep input: missing duration; a sweep input needs start, amplitude, f0, f1, duration",
        ),
        # numbers that are not finite
        ("lon=step,start=1e999,amplitude=1", "start='1e999': not a finite number"),
        ("lon=step,start=1,amplitude=" + "9" * 400, "amplitude='" + "9" * 400 + "': not a finite number"),
        (
            "lon=step,start=1,amplitude=inf%",
            "Step: amplitude = inf is invalid; amplitude must be a finite number (in, or % of travel with percent_of)",
        ),
        ("lon=step,start=nan,amplitude=1", "Step: start = 'nan' is invalid; start must be a finite number (s)"),
    ],
)
def test_written_inputs_check_units_names_and_numbers(text, message):
    from helidyn.sim.inputs.spec import parse_control_input

    with pytest.raises(ValueError) as e:
        parse_control_input(text, TRAVEL)
    assert str(e.value) == message


def test_inputs_from_a_study_table_take_units_too():
    """A study file writes parameters as TOML values: a string with a unit is read like the CLI's."""
    from helidyn.sim.inputs.spec import from_spec

    inp = from_spec("doublet", {"start": "1s", "amplitude": "0.5in", "width": 0.5}, 10.0)
    assert (inp.start, inp.amplitude, inp.width) == (1.0, 0.5, 0.5)
    with pytest.raises(ValueError, match=r"^f0='1in': unit 'in' not allowed; the unit of f0 is Hz"):
        from_spec("sweep", {"start": 0, "amplitude": 1, "f0": "1in", "f1": 2, "duration": 5}, 10.0)
    with pytest.raises(ValueError, match=r"^input kind \['step'\] is not one of step"):
        from_spec(["step"], {}, 10.0)
