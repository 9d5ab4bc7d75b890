"""Large studies: many independent cases (trim, linear model and modes, simulation) run with Dask.

A *study* is a TOML file that says which cases to run and what to compute for each.
Cases are expanded from grids (full factorial) and seeded random samples of aircraft
parameters and flight conditions; each case is computed on its own, so the cases are
independent tasks that run in-process or on a Dask cluster (a local one by default),
and the same study and seeds give bit-identical results whichever way they run.
Results stream into Parquet files as cases finish; an interrupted study resumes from
what is on disk.

Study file format
=================
::

    [study]
    name = "example"              # letters, digits, _ . - (used in file names); required
    description = "free text"
    aircraft = "ah1g"             # built-in name or aircraft TOML file (relative to this file)
    rpm_mode = "governed"         # or "constant" (9-DOF, rotor speed held)
    scas = "ah1g_example"         # optional SCAS file or built-in name
    seed = 2024                   # master seed of all random sampling (integer >= 0, default 0)
    batch_size = 8                # optional: cases per Dask task (default: chosen from the work)

    [inputs.lon_doublet]          # named pilot inputs for simulations (increments, in)
    lon = { kind = "doublet", start = 1.0, amplitude = 0.5, width = 1.0 }
    ped = [ { kind = "step", start = 2.0, amplitude = "5%" } ]   # a list is summed; "%" of travel

    [[group]]                     # one or more groups; each has its own cases and computations
    name = "envelope"             # required, unique
    compute = ["trim", "linearize", "modes", "simulate"]   # trim is always done; modes implies linearize
    keep = ["power_*", "theta_deg", "mode_*"]              # output columns to keep (fnmatch patterns;
                                                           # default all).  Inputs are always kept.
    # aircraft, rpm_mode and scas may be given here too: they override [study] for this group

    [group.fixed]                 # one value for every case of the group
    altitude = 1000               # ft
    [group.grid]                  # full factorial over these (in the order written)
    weight = [7500, 8500, 9500]                   # a list of values ...
    airspeed = { start = 0, stop = 120, step = 30 }   # ... or an inclusive range (step or num)
    [group.random]                # Monte Carlo: n seeded samples, crossed with every grid point
    n = 20
    cg_station = { distribution = "uniform", low = 190, high = 200 }
    cg_waterline = { distribution = "normal", mean = 73, std = 1 }
    #  distributions: uniform (low, high), normal (mean, std), triangular (low, mode, high),
    #  integers (low, high, both inclusive), choice (values, optional weights)
    [group.linearize]
    model = "6dof"                # App. I 8-state model (default) or "full" (any trim, turns included)
    [group.simulate]
    duration = 10.0               # s (or "10s"; default 10 s)
    dt = 0.01                     # s, RK4 step (default 0.01 s)
    metrics = ["nz", "q", "theta_deg"]    # history columns reduced to min, max, mean, std, final
                                          # (default nz, airspeed_kt, altitude_ft, theta_deg, phi_deg, p, q, r)
    history = ["t", "q", "nz"]            # columns kept as a time-history file per case (patterns;
                                          # default none)

Variables (in ``fixed``, ``grid`` and ``random``):

* flight conditions, as numbers in the unit shown or as quantities with a unit
  (``"100fps"``, ``"3deg"``): ``airspeed`` (kt), ``altitude`` (ft), ``climb_rate`` (ft/min) or
  ``flight_path_angle`` (deg), ``sideslip`` (deg; track from heading), ``heading`` (deg),
  ``turn_rate`` (deg/s) or ``bank`` (deg), ``lateral`` ("sideslip", "wings_level",
  "ball_centred"), ``temperature_deviation`` (deg R from ISA; numbers only);
* aircraft parameters: any key :meth:`helidyn.config.loader.Aircraft.replace` takes
  (``weight``, ``cg_station``, ``mass.ixx``, a Table J-1 mnemonic such as ``WAITIC``), in the
  unit of the aircraft file (lb, in, ...);
* simulation: ``input`` (a name from ``[inputs]`` or "none"), ``turbulence`` (Dryden severity
  "off", "light", "moderate", "severe"), ``turbulence_seed`` (integer >= 0).

Unset flight conditions default to level, unaccelerated flight at sea level, hover; every
case is trimmed from the solver's default guess (no continuation from a neighbouring case).

Outputs (the names ``keep`` selects from)
-----------------------------------------
* trim: ``trim_success`` (always kept), ``lon_in`` ... ``ped_in`` (in), ``lon_pct`` ...
  ``ped_pct`` (% travel), ``theta0_deg``, ``A1s_deg``, ``B1s_deg``, ``theta0_tr_deg``,
  ``theta_deg``, ``phi_deg``, ``trim_sideslip_deg``, ``trim_turn_rate_deg_s``, ``a0_deg``,
  ``a1s_deg``, ``b1s_deg``, ``a1_deg``, ``b1_deg``, ``mu``, ``power_hp``, ``power_mr_hp``,
  ``power_tr_hp``, ``torque_mr_ftlb``, ``torque_tr_ftlb``, ``thrust_lb``, ``tr_thrust_lb``,
  ``max_residual``, ``nfev``;
* linearize: ``lin_model``, ``lin_states``, ``lin_A`` and ``lin_B`` (row-major lists) and the 60
  derivatives ``deriv_Xu`` ... ``deriv_N_ped`` of :func:`helidyn.analysis.linearize.derivative_table`;
* modes: ``mode_name``, ``mode_real``, ``mode_imag``, ``mode_wn``, ``mode_zeta`` (lists, slowest
  first), ``modes_max_real`` (1/s; > 0 unstable), ``modes_stable``;
* simulate: ``sim_success``, ``sim_message``, ``sim_t_end_s``, ``sim_clipped_samples`` and
  ``sim_<metric>_<min|max|mean|std|final>`` per metric.

Seeds and determinism
---------------------
Random samples are drawn once, in the driver, from ``numpy.random.SeedSequence([seed,
crc32(group), crc32(variable)])``: each variable has its own stream, so adding a variable does
not change the others.  The same ``n`` samples are crossed with every grid point (common random
numbers: differences between grid points are not blurred by different draws).  A simulation
with turbulence and no ``turbulence_seed`` variable gets a seed derived from the study seed, the
group and the sample number, so again every grid point sees the same realisations.  Workers
receive fully specified cases and never draw random numbers, and no case depends on another
(no trim continuation between cases), so results are identical in-process and distributed.

Output directory
----------------
``study.json`` (the normalised study, used by resume), ``study.toml`` (the file as given),
``manifest.json`` (sessions and part files), ``results/part-NNNNNN.parquet`` (one file per batch
of finished cases, written atomically), ``results.parquet`` (all cases in study order, written
when the study is complete), ``histories/<case_id>.parquet`` (time histories, when asked) and
``summary/`` (plots and Monte Carlo statistics).  One row per case: ``case`` (study order),
``case_id``, ``group``, ``index``, ``grid_index``, ``sample``, ``success``, ``stage`` (where it
failed), ``message``, the inputs (every flight condition, the aircraft parameters named in the
study, the simulation variables), the kept outputs, and the bookkeeping columns
:data:`BOOKKEEPING_COLUMNS` (session and timing: the only columns that differ between
identical runs).  Units are in each Parquet field's metadata (``unit``).

A case whose computation raises records ``success = False``, the stage and the error message;
the study goes on.  A task lost with its worker is recorded with stage ``"worker"`` and is
computed again by :func:`resume_study` (such failures are not properties of the case).

API: :func:`load_study`, :func:`run_study`, :func:`resume_study`, :func:`load_results`,
:func:`load_history`, :func:`summarize`, :func:`mean_confidence_interval`, :func:`compute_case`,
:func:`main` (``helidyn study run FILE | resume DIR | summary DIR``).
Needs the ``pyarrow`` package, and ``dask[distributed]`` for cluster runs.
"""
from __future__ import annotations

import argparse
import dataclasses
import fnmatch
import functools
import hashlib
import itertools
import json
import math
import os
import re
import signal
import socket
import sys
import threading
import time
import tomllib
import zlib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from helidyn.sim.inputs.spec import KINDS, from_spec

FORMAT = "helidyn-study/1"
BUILTIN_STUDIES = {"example": "example_study.toml"}
MAX_CASES = 1_000_000          # a typo in a range should not silently ask for a billion cases
NAME_RE = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")

# columns that change between two runs of the same study (when and how fast it ran)
BOOKKEEPING_COLUMNS = ("session", "t_case_s", "t_trim_s", "t_linearize_s", "t_simulate_s")

# Cost of one case on the project's 2-core machine (warm numba cache, bench/study_bench.py), s.
# Used only to choose in-process vs cluster and the number of cases per Dask task.
_COST_TRIM_S = 0.0015
_COST_LINEARIZE_S = 0.004            # App. I model and modes
_COST_SIM_STEP_S = 3e-5              # RK4 step on simulate()'s compiled path (no turbulence)
_COST_SIM_TURB_STEP_S = 1.3e-4       # with Dryden turbulence (stepped from Python)
# Starting a LocalCluster and loading the model in its workers takes ~2.5 s here, and two
# worker processes give only ~1.2x the throughput of one on this 2-vCPU machine (measured with
# plain multiprocessing too), so a cluster pays off only from ~15 s of work; on machines with
# more real cores the break-even comes sooner, and --workers / scheduler= force a cluster.
_INPROCESS_BELOW_S = 15.0
_TASK_TARGET_S = 0.25          # aim for tasks at least this long: Dask's per-task overhead is ~ms


class StudyError(ValueError):
    """A study-file problem, naming the file, the key, the value and what is allowed."""

    def __init__(self, file, key, value=None, allowed="", *, has_value=True):
        self.file, self.key, self.value, self.allowed = file, key, value, allowed
        where = f"{file}: " if file else ""
        val = f" = {value!r}" if has_value else ""
        super().__init__(f"{where}{key}{val}: {allowed}")


def _missing(file, key, allowed):
    return StudyError(file, key, allowed=allowed, has_value=False)


# ----------------------------------------------------------------------------- variables
@dataclass(frozen=True)
class _Cond:
    """A flight-condition variable: column name, parse_quantity kind, display unit, unit -> internal."""
    column: str
    kind: str | None
    unit: str
    factor: float


def _conditions():
    from helidyn.units import FPS_PER_KT, RAD_PER_DEG

    return {
        "airspeed": _Cond("airspeed_kt", "speed", "kt", FPS_PER_KT),
        "altitude": _Cond("altitude_ft", "length", "ft", 1.0),
        "climb_rate": _Cond("climb_rate_fpm", "speed", "fpm", 1.0 / 60.0),
        "flight_path_angle": _Cond("flight_path_angle_deg", "angle", "deg", RAD_PER_DEG),
        "sideslip": _Cond("sideslip_deg", "angle", "deg", RAD_PER_DEG),
        "heading": _Cond("heading_deg", "angle", "deg", RAD_PER_DEG),
        "turn_rate": _Cond("turn_rate_deg_s", "angular_rate", "deg/s", RAD_PER_DEG),
        "bank": _Cond("bank_deg", "angle", "deg", RAD_PER_DEG),
        "lateral": _Cond("lateral", None, "", 1.0),
        "temperature_deviation": _Cond("temperature_deviation_degR", None, "degR", 1.0),
    }


CONDITIONS = _conditions()
CONDITION_DEFAULTS = {"airspeed": 0.0, "altitude": 0.0, "climb_rate": None, "flight_path_angle": None,
                      "sideslip": 0.0, "heading": 0.0, "turn_rate": None, "bank": None, "lateral": "sideslip",
                      "temperature_deviation": 0.0}
LATERAL = ("sideslip", "wings_level", "ball_centred")
SIM_VARIABLES = ("input", "turbulence", "turbulence_seed")
SEVERITIES = ("off", "light", "moderate", "severe")
COMPUTE = ("trim", "linearize", "modes", "simulate")
DISTRIBUTIONS = {"uniform": ("low", "high"), "normal": ("mean", "std"), "triangular": ("low", "mode", "high"),
                 "integers": ("low", "high"), "choice": ("values",)}
DEFAULT_METRICS = ("nz", "airspeed_kt", "altitude_ft", "theta_deg", "phi_deg", "p", "q", "r")
METRIC_STATS = ("min", "max", "mean", "std", "final")


def _is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


# ----------------------------------------------------------------------------- output catalogue
def _trim_columns():
    c = [("trim_success", "bool", "", "trim found a flyable equilibrium")]
    for k in ("lon", "col", "lat", "ped"):
        c.append((f"{k}_in", "f8", "in", f"{k} control position (internal convention)"))
    for k in ("lon", "col", "lat", "ped"):
        c.append((f"{k}_pct", "f8", "%", f"{k} control, percent of travel"))
    for k in ("theta0", "A1s", "B1s", "theta0_tr"):
        c.append((f"{k}_deg", "f8", "deg", f"blade angle {k}"))
    c += [("theta_deg", "f8", "deg", "pitch attitude"), ("phi_deg", "f8", "deg", "roll attitude"),
          ("trim_sideslip_deg", "f8", "deg", "track angle from heading (solved or given)"),
          ("trim_turn_rate_deg_s", "f8", "deg/s", "turn rate (solved or given)")]
    for k in ("a0", "a1s", "b1s", "a1", "b1"):
        c.append((f"{k}_deg", "f8", "deg", f"flapping {k}"))
    c += [("mu", "f8", "", "advance ratio"),
          ("power_hp", "f8", "hp", "power required"), ("power_mr_hp", "f8", "hp", "main-rotor power"),
          ("power_tr_hp", "f8", "hp", "tail-rotor power"), ("torque_mr_ftlb", "f8", "ft lb", "main-rotor torque"),
          ("torque_tr_ftlb", "f8", "ft lb", "tail-rotor torque"), ("thrust_lb", "f8", "lb", "main-rotor thrust"),
          ("tr_thrust_lb", "f8", "lb", "tail-rotor thrust"),
          ("max_residual", "f8", "", "largest trim residual / its tolerance"),
          ("nfev", "i8", "", "model evaluations of the trim")]
    return c


def _derivative_names():
    # the names helidyn.analysis.linearize.derivative_table gives (rows X Z M Y L N)
    names = []
    for r in ("X", "Z", "M", "Y", "L", "N"):
        names += [f"{r}{s}" for s in ("u", "w", "q", "v", "p", "r")]
        names += [f"{r}_{c}" for c in ("lon", "col", "lat", "ped")]
    return names


def _derivative_unit(name):
    force = name[0] in "XYZ"
    if "_" in name:
        return "ft/(s^2 in)" if force else "rad/(s^2 in)"
    s = name[1:]
    if force:
        return "1/s" if s in "uwv" else "ft/(s rad)"
    return "rad/(ft s)" if s in "uwv" else "1/s"


def _linearize_columns():
    c = [("lin_model", "str", "", "6dof (App. I) or full"), ("lin_states", "list<str>", "", "state names"),
         ("lin_A", "list<f8>", "", "state matrix F, row-major, SI-free internal units"),
         ("lin_B", "list<f8>", "", "control matrix G, row-major (per inch)")]
    for n in _derivative_names():
        c.append((f"deriv_{n}", "f8", _derivative_unit(n), f"stability/control derivative {n}"))
    return c


def _modes_columns():
    return [("mode_name", "list<str>", "", "mode names (helidyn.analysis.modes)"),
            ("mode_real", "list<f8>", "1/s", "eigenvalue real parts"),
            ("mode_imag", "list<f8>", "rad/s", "eigenvalue imaginary parts (>= 0)"),
            ("mode_wn", "list<f8>", "rad/s", "natural frequencies"),
            ("mode_zeta", "list<f8>", "", "damping ratios"),
            ("modes_max_real", "f8", "1/s", "largest eigenvalue real part (> 0: unstable)"),
            ("modes_stable", "bool", "", "every eigenvalue has a negative real part")]


def _simulate_columns(metrics):
    c = [("sim_success", "bool", "", "simulation completed"), ("sim_message", "str", "", "simulation message"),
         ("sim_t_end_s", "f8", "s", "last simulated time"),
         ("sim_clipped_samples", "i8", "", "samples with a control clipped to its travel")]
    for m in metrics:
        for s in METRIC_STATS:
            c.append((f"sim_{m}_{s}", "f8", "", f"{s} of {m} over the run"))
    return c


def _history_columns():
    """Columns of a helidyn.sim.run time history (for checking metric and history names)."""
    try:
        from helidyn.sim.run import _columns
        return tuple(_columns())
    except Exception:        # pragma: no cover - the run module changed; names are checked per case
        return None


# ----------------------------------------------------------------------------- study loading
@dataclass
class Case:
    """One case: its place in the study and every input value (display units, see module doc)."""
    case: int
    case_id: str
    group: str
    index: int
    grid_index: int
    sample: int | None
    values: dict

    def to_dict(self):
        return dataclasses.asdict(self)


@dataclass
class Study:
    """A validated study: the normalised, JSON-serialisable ``spec`` and where it came from."""
    spec: dict
    source: str = "<dict>"
    text: str | None = None

    @property
    def name(self):
        return self.spec["name"]

    @functools.cached_property
    def hash(self):
        """SHA-256 of the normalised study (aircraft file contents included)."""
        return hashlib.sha256(json.dumps(self.spec, sort_keys=True).encode()).hexdigest()

    @functools.cached_property
    def _cases(self):
        return _expand(self.spec)

    def cases(self) -> list[Case]:
        """Every case of the study, in study order."""
        return self._cases

    @property
    def n_cases(self):
        return len(self._cases)

    def schema(self):
        """The pyarrow schema of the result rows."""
        return _schema(self.spec)

    def estimate_seconds(self, case: Case) -> float:
        """Rough cost of one case (s) on the reference machine."""
        return _estimate(self.spec["groups"][_group_index(self.spec, case.group)])


def _group_index(spec, name):
    for i, g in enumerate(spec["groups"]):
        if g["name"] == name:
            return i
    raise KeyError(name)


def _estimate(g):
    t = _COST_TRIM_S
    if "linearize" in g["compute"]:
        t += _COST_LINEARIZE_S
    if "simulate" in g["compute"]:
        turb = g["fixed"].get("turbulence", "off") != "off" or "turbulence" in g["grid"] or \
            "turbulence" in ((g["random"] or {}).get("vars") or {})
        step = _COST_SIM_TURB_STEP_S if turb else _COST_SIM_STEP_S
        t += step * g["simulate"]["duration"] / g["simulate"]["dt"]
    return t


def load_study(source: str | Path | Mapping | Study, base_dir: str | Path | None = None) -> Study:
    """Read and validate a study: a TOML path, a built-in name (``"example"``) or a dict.

    Relative aircraft, SCAS and CSV paths are resolved against the file's directory (for a
    dict: ``base_dir``, default the working directory).  Raises :class:`StudyError`.
    """
    if isinstance(source, Study):
        return source
    if isinstance(source, Mapping):
        return Study(_normalise(dict(source), "<dict>", Path(base_dir or os.getcwd()).resolve()), "<dict>", None)
    text_src = str(source)
    if text_src in BUILTIN_STUDIES:
        text = resources.files("helidyn.config").joinpath("data", BUILTIN_STUDIES[text_src]).read_text()
        label = f"<built-in {BUILTIN_STUDIES[text_src]}>"
        bdir = Path(base_dir or os.getcwd()).resolve()
    else:
        p = Path(source)
        if not p.is_file():
            raise _missing(str(p), "file", "no such study file (built-in studies: "
                           + ", ".join(BUILTIN_STUDIES) + ")")
        text, label = p.read_text(), str(p)
        bdir = Path(base_dir).resolve() if base_dir else p.resolve().parent
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _missing(label, "TOML", f"not valid TOML: {exc}") from None
    return Study(_normalise(data, label, bdir), label, text)


def _check_keys(file, prefix, table, allowed):
    for k in table:
        if k not in allowed:
            raise StudyError(file, f"{prefix}.{k}" if prefix else k, table[k],
                             "unknown key; allowed: " + ", ".join(allowed))


def _name(file, key, v, required=True):
    if v is None and not required:
        return None
    if not isinstance(v, str) or not NAME_RE.match(v):
        if v is None:
            raise _missing(file, key, "missing; a name of letters, digits, _ . - is required")
        raise StudyError(file, key, v, "a name of letters, digits, _ . - (starting with a letter, digit or _)")
    return v


def _file_sha(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _resolve_aircraft(file, key, v, bdir):
    from helidyn.config.loader import BUILTIN, ConfigError, load_aircraft

    if v is None:
        v = "ah1g"
    if not isinstance(v, str) or not v:
        raise StudyError(file, key, v, "a built-in aircraft name (" + ", ".join(BUILTIN) + ") or a TOML file path")
    if v.lower() in BUILTIN:
        src, sha = v.lower(), None
    else:
        p = (bdir / v).resolve()
        if not p.is_file():
            raise StudyError(file, key, v, f"no such aircraft file ({p}); built-in: " + ", ".join(BUILTIN))
        src, sha = str(p), _file_sha(p)
    try:
        ac = load_aircraft(src)
    except ConfigError as exc:
        raise StudyError(file, key, v, f"the aircraft does not load: {exc}") from None
    return {"source": src, "sha256": sha}, ac


def _resolve_scas(file, key, v, bdir):
    if v is None or v == "":
        return None
    from helidyn.model.scas import BUILTIN, load_scas

    if not isinstance(v, str):
        raise StudyError(file, key, v, "a SCAS file path or built-in name (" + ", ".join(BUILTIN) + ")")
    if v in BUILTIN:
        src, sha = v, None
    else:
        p = (bdir / v).resolve()
        if not p.is_file():
            raise StudyError(file, key, v, f"no such SCAS file ({p}); built-in: " + ", ".join(BUILTIN))
        src, sha = str(p), _file_sha(p)
    try:
        load_scas(src)
    except ValueError as exc:
        raise StudyError(file, key, v, f"the SCAS configuration does not load: {exc}") from None
    return {"source": src, "sha256": sha}


def _classify(file, key, name, inputs):
    """Variable kind: ("cond", _Cond) | ("sim", name) | ("ac", (section, Param))."""
    if name in CONDITIONS:
        return "cond", CONDITIONS[name]
    if name in SIM_VARIABLES:
        return "sim", name
    from helidyn.config.schema import lookup

    try:
        section, prm = lookup(name)
    except KeyError:
        import difflib

        from helidyn.config.schema import ALIASES, all_params

        known = list(CONDITIONS) + list(SIM_VARIABLES) + list(ALIASES) + [f"{s}.{p.key}" for s, p in all_params()]
        close = difflib.get_close_matches(name, known, n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise StudyError(file, key, allowed=f"unknown variable; {hint}allowed: flight conditions ("
                         + ", ".join(CONDITIONS) + "), simulation variables (" + ", ".join(SIM_VARIABLES)
                         + ") or an aircraft parameter (section.key such as mass.weight, an alias such as "
                         "weight, cg_station, cg_waterline, cg_buttline, rotor_speed, or a Table J-1 mnemonic)",
                         has_value=False) from None
    if prm.kind == "vector4":
        raise StudyError(file, key, allowed=f"{section}.{prm.key} is a 4-vector and cannot be varied by a study",
                         has_value=False)
    return "ac", (section, prm)


def _value(file, key, kind, info, v, inputs, check_range=True):
    """One variable value, validated, in display units."""
    if kind == "cond":
        c = info
        if c.column == "lateral":
            if v not in LATERAL:
                raise StudyError(file, key, v, "one of " + ", ".join(repr(x) for x in LATERAL))
            return v
        if c.kind is None:
            if not _is_num(v):
                raise StudyError(file, key, v, f"a finite number ({c.unit})")
            return float(v)
        if isinstance(v, str):
            from helidyn.units import parse_quantity
            try:
                return parse_quantity(v, c.kind, c.unit) / c.factor
            except ValueError as exc:
                raise StudyError(file, key, v, f"a number in {c.unit} or a quantity with a unit: {exc}") from None
        if not _is_num(v):
            raise StudyError(file, key, v, f"a finite number ({c.unit}) or a quantity such as '10{c.unit}'")
        if check_range and c.column == "airspeed_kt" and v < 0:
            raise StudyError(file, key, v, "an airspeed >= 0 kt (use sideslip = 180 for rearward flight)")
        return float(v)
    if kind == "sim":
        if info == "input":
            if not isinstance(v, str) or (v != "none" and v not in inputs):
                raise StudyError(file, key, v, "'none' or the name of an [inputs] table ("
                                 + (", ".join(inputs) or "none defined") + ")")
            return v
        if info == "turbulence":
            if v not in SEVERITIES:
                raise StudyError(file, key, v, "one of " + ", ".join(repr(s) for s in SEVERITIES))
            return v
        if not isinstance(v, int) or isinstance(v, bool) or not 0 <= v < 2 ** 63:
            raise StudyError(file, key, v, "an integer seed >= 0")
        return int(v)
    section, prm = info
    if prm.kind == "str":
        if v not in prm.choices:
            raise StudyError(file, key, v, prm.allowed())
        return v
    if not _is_num(v):
        raise StudyError(file, key, v, f"{prm.allowed()} ({prm.unit})")
    if prm.kind == "int":
        if float(v) != int(v):
            raise StudyError(file, key, v, f"{prm.allowed()} ({prm.unit})")
        v = int(v)
    else:
        v = float(v)
    if check_range:
        low = v <= prm.lo if prm.lo_open else v < prm.lo
        high = v >= prm.hi if prm.hi_open else v > prm.hi
        if low or high:
            raise StudyError(file, key, v, f"{prm.allowed()} ({prm.unit})")
    return v


def _grid_values(file, key, kind, info, spec, inputs):
    if isinstance(spec, list):
        if not spec:
            raise StudyError(file, key, spec, "a non-empty list of values or a range {start, stop, step | num}")
        return [_value(file, f"{key}[{i}]", kind, info, v, inputs) for i, v in enumerate(spec)]
    if isinstance(spec, dict):
        _check_keys(file, key, spec, ("start", "stop", "step", "num"))
        if "start" not in spec or "stop" not in spec or (("step" in spec) == ("num" in spec)):
            raise StudyError(file, key, spec, "a range needs start, stop and one of step or num")
        if kind == "cond" and info.kind is None and info.column == "lateral" or kind == "sim" and info != "turbulence_seed" \
                or kind == "ac" and info[1].kind == "str":
            raise StudyError(file, key, spec, "a range needs a numeric variable; give a list")
        conv = (lambda k, v: _value(file, f"{key}.{k}", kind, info, v, inputs, check_range=False))
        start, stop = float(conv("start", spec["start"])), float(conv("stop", spec["stop"]))
        if "num" in spec:
            num = spec["num"]
            if not isinstance(num, int) or isinstance(num, bool) or not 1 <= num <= MAX_CASES:
                raise StudyError(file, f"{key}.num", num, f"an integer from 1 to {MAX_CASES}")
            vals = np.linspace(start, stop, num)
        else:
            step = float(conv("step", spec["step"]))
            if not step > 0 or stop < start:
                raise StudyError(file, f"{key}.step", spec["step"], "a step > 0 with stop >= start")
            count = int(math.floor((stop - start) / step + 1e-9)) + 1
            if count > MAX_CASES:
                raise StudyError(file, f"{key}.step", spec["step"], f"at most {MAX_CASES} values per range")
            vals = start + step * np.arange(count)
        # round away the last-bit noise of start + k*step so 0.1-steps print and compare as typed
        out = [float(f"{v:.12g}") for v in vals]
        return [_value(file, key, kind, info, int(v) if kind == "sim" or kind == "ac" and info[1].kind == "int"
                       else v, inputs) for v in out]
    raise StudyError(file, key, spec, "a list of values or a range {start, stop, step | num}")


def _distribution(file, key, kind, info, spec, inputs):
    if not isinstance(spec, dict) or "distribution" not in spec:
        raise StudyError(file, key, spec, "a table with distribution = one of " + ", ".join(DISTRIBUTIONS))
    d = spec["distribution"]
    if d not in DISTRIBUTIONS:
        raise StudyError(file, f"{key}.distribution", d, "one of " + ", ".join(DISTRIBUTIONS))
    allowed = DISTRIBUTIONS[d] + (("weights",) if d == "choice" else ())
    _check_keys(file, key, {k: v for k, v in spec.items() if k != "distribution"}, allowed)
    for k in DISTRIBUTIONS[d]:
        if k not in spec:
            raise _missing(file, f"{key}.{k}", f"missing; a {d} distribution needs " + ", ".join(DISTRIBUTIONS[d]))
    numeric = not (kind == "cond" and info.column == "lateral" or kind == "sim" and info != "turbulence_seed"
                   or kind == "ac" and info[1].kind == "str")
    integral = kind == "sim" or kind == "ac" and info[1].kind == "int"
    out = {"distribution": d}
    if d == "choice":
        vals = spec["values"]
        if not isinstance(vals, list) or not vals:
            raise StudyError(file, f"{key}.values", vals, "a non-empty list of values")
        out["values"] = [_value(file, f"{key}.values[{i}]", kind, info, v, inputs) for i, v in enumerate(vals)]
        if "weights" in spec:
            w = spec["weights"]
            if (not isinstance(w, list) or len(w) != len(vals) or not all(_is_num(x) and x >= 0 for x in w)
                    or sum(w) <= 0):
                raise StudyError(file, f"{key}.weights", w, f"a list of {len(vals)} numbers >= 0 with a positive sum")
            out["weights"] = [float(x) / sum(w) for x in w]
        return out
    if not numeric:
        raise StudyError(file, f"{key}.distribution", d, "this variable takes values from a list: use 'choice'")
    if integral and d != "integers":
        raise StudyError(file, f"{key}.distribution", d, "an integer variable: use 'integers' or 'choice'")
    if d == "integers" and not integral:
        raise StudyError(file, f"{key}.distribution", d, "'integers' is for integer variables; use 'uniform'")
    for k in DISTRIBUTIONS[d]:
        v = spec[k]
        if d == "integers":
            if not isinstance(v, int) or isinstance(v, bool) or v < 0:
                raise StudyError(file, f"{key}.{k}", v, "an integer >= 0")
            out[k] = int(v)
        else:
            out[k] = float(_value(file, f"{key}.{k}", kind, info, v, inputs, check_range=False))
    if d in ("uniform", "integers", "triangular") and not out["high"] > out["low"] - (d == "integers"):
        raise StudyError(file, f"{key}.high", spec["high"], f"greater than low = {spec['low']!r}")
    if d == "triangular" and not out["low"] <= out["mode"] <= out["high"]:
        raise StudyError(file, f"{key}.mode", spec["mode"], "between low and high")
    if d == "normal" and out["std"] < 0:
        raise StudyError(file, f"{key}.std", spec["std"], "a standard deviation >= 0")
    return out


def _inputs_spec(file, data, bdir, travel):
    from helidyn.sim.inputs import CONTROL_NAMES

    if not isinstance(data, dict):
        raise StudyError(file, "inputs", data, "a table of named input tables, e.g. [inputs.lon_doublet]")
    out = {}
    for name, table in data.items():
        key = f"inputs.{name}"
        _name(file, key, name)
        if name == "none":
            raise StudyError(file, key, name, "'none' means no input; choose another name")
        if not isinstance(table, dict) or not table:
            raise StudyError(file, key, table, "a table with one or more of " + ", ".join(CONTROL_NAMES))
        _check_keys(file, key, table, CONTROL_NAMES)
        spec = {}
        for ctl, items in table.items():
            items = items if isinstance(items, list) else [items]
            terms = []
            for i, it in enumerate(items):
                k = f"{key}.{ctl}" + (f"[{i}]" if len(items) > 1 else "")
                if not isinstance(it, dict) or "kind" not in it:
                    raise StudyError(file, k, it, "a table with kind = one of " + ", ".join(KINDS)
                                     + " and that kind's parameters")
                if it["kind"] not in KINDS:
                    raise StudyError(file, f"{k}.kind", it["kind"], "one of " + ", ".join(KINDS))
                term = dict(it)
                if term["kind"] == "csv" and isinstance(term.get("path"), str):
                    term["path"] = str((bdir / term["path"]).resolve())
                try:
                    _make_input(term, travel[ctl])
                except (TypeError, ValueError) as exc:
                    raise StudyError(file, k, it, f"not a valid {it['kind']} input: {exc}") from None
                terms.append(term)
            spec[ctl] = terms
        out[name] = spec
    return out


def _make_input(term, travel_in):
    return from_spec(term["kind"], {k: v for k, v in term.items() if k != "kind"}, travel_in)


def _normalise(data, file, bdir):
    """Validate the parsed TOML and return the normalised spec (see module doc)."""
    from helidyn.model.controls import travel_ranges

    _check_keys(file, "", data, ("study", "inputs", "group"))
    st = data.get("study")
    if not isinstance(st, dict):
        raise _missing(file, "study", "a [study] table with at least name is required")
    _check_keys(file, "study", st, ("name", "description", "aircraft", "rpm_mode", "scas", "seed", "batch_size"))
    name = _name(file, "study.name", st.get("name"))
    desc = st.get("description", "")
    if not isinstance(desc, str):
        raise StudyError(file, "study.description", desc, "text")
    seed = st.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2 ** 63:
        raise StudyError(file, "study.seed", seed, "an integer >= 0")
    bsize = st.get("batch_size")
    if bsize is not None and (not isinstance(bsize, int) or isinstance(bsize, bool) or not 1 <= bsize <= 100000):
        raise StudyError(file, "study.batch_size", bsize, "an integer from 1 to 100000")
    rpm = st.get("rpm_mode", "governed")
    if rpm not in ("governed", "constant"):
        raise StudyError(file, "study.rpm_mode", rpm, "'governed' or 'constant'")
    ac_default, ac_base = _resolve_aircraft(file, "study.aircraft", st.get("aircraft"), bdir)
    scas_default = _resolve_scas(file, "study.scas", st.get("scas"), bdir)
    travel = {n: hi - lo for n, (lo, hi) in zip(("lon", "col", "lat", "ped"), travel_ranges(ac_base))}
    inputs = _inputs_spec(file, data.get("inputs", {}), bdir, travel)
    groups_raw = data.get("group")
    if not isinstance(groups_raw, list) or not groups_raw:
        raise _missing(file, "group", "at least one [[group]] table is required")
    hist_cols = _history_columns()
    groups, seen, ac_spelling = [], set(), {}
    for gi, g in enumerate(groups_raw):
        pre = f"group[{gi}]"
        if not isinstance(g, dict):
            raise StudyError(file, pre, g, "a [[group]] table")
        gname = _name(file, f"{pre}.name", g.get("name"))
        pre = f"group.{gname}"
        if gname in seen:
            raise StudyError(file, f"{pre}.name", gname, "group names must be unique")
        seen.add(gname)
        _check_keys(file, pre, g, ("name", "description", "compute", "keep", "aircraft", "rpm_mode", "scas",
                                   "fixed", "grid", "random", "linearize", "simulate"))
        compute = g.get("compute", ["trim"])
        if not isinstance(compute, list) or not all(c in COMPUTE for c in compute):
            raise StudyError(file, f"{pre}.compute", compute, "a list of " + ", ".join(COMPUTE))
        comp = ["trim"] + [c for c in COMPUTE[1:] if c in compute or (c == "linearize" and "modes" in compute)]
        gac, gac_obj = (ac_default, ac_base) if "aircraft" not in g else \
            _resolve_aircraft(file, f"{pre}.aircraft", g["aircraft"], bdir)
        grpm = g.get("rpm_mode", rpm)
        if grpm not in ("governed", "constant"):
            raise StudyError(file, f"{pre}.rpm_mode", grpm, "'governed' or 'constant'")
        gscas = scas_default if "scas" not in g else _resolve_scas(file, f"{pre}.scas", g["scas"], bdir)
        lin = None
        if "linearize" in g and "linearize" not in comp:
            raise StudyError(file, f"{pre}.linearize", g["linearize"], "compute does not list 'linearize' or 'modes'")
        if "linearize" in comp:
            lt = g.get("linearize", {})
            if not isinstance(lt, dict):
                raise StudyError(file, f"{pre}.linearize", lt, "a table with model = '6dof' or 'full'")
            _check_keys(file, f"{pre}.linearize", lt, ("model",))
            model = lt.get("model", "6dof")
            if model not in ("6dof", "full"):
                raise StudyError(file, f"{pre}.linearize.model", model, "'6dof' (App. I) or 'full'")
            lin = {"model": model}
        sim = None
        if "simulate" in g and "simulate" not in comp:
            raise StudyError(file, f"{pre}.simulate", g["simulate"], "compute does not list 'simulate'")
        if "simulate" in comp:
            sim = _simulate_spec(file, f"{pre}.simulate", g.get("simulate", {}), hist_cols)
        variables = {}
        fixed, grid, random_ = {}, {}, None
        for part in ("fixed", "grid", "random"):
            t = g.get(part, {})
            if not isinstance(t, dict):
                raise StudyError(file, f"{pre}.{part}", t, f"a [group.{part}] table of variables")
            t = _flatten_sections(t)
            for var, spec in t.items():
                if part == "random" and var == "n":
                    continue
                key = f"{pre}.{part}.{var}"
                if var in variables:
                    raise StudyError(file, key, spec, f"already set in group.{variables[var]}; set each variable "
                                     "in one of fixed, grid, random")
                kind, info = _classify(file, key, var, inputs)
                if kind == "sim" and sim is None:
                    raise StudyError(file, key, spec, "a simulation variable, but compute does not list 'simulate'")
                if kind == "ac":
                    canon = f"{info[0]}.{info[1].key}"
                    if ac_spelling.setdefault(canon, var) != var:
                        raise StudyError(file, key, allowed=f"{canon} is already named {ac_spelling[canon]!r} in "
                                         "this study; use one spelling", has_value=False)
                variables[var] = part
                if part == "fixed":
                    fixed[var] = _value(file, key, kind, info, spec, inputs)
                elif part == "grid":
                    grid[var] = _grid_values(file, key, kind, info, spec, inputs)
                else:
                    if random_ is None:
                        random_ = {"n": None, "vars": {}}
                    random_["vars"][var] = _distribution(file, key, kind, info, spec, inputs)
            if part == "random" and "random" in g:
                n = t.get("n")
                if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= MAX_CASES:
                    raise StudyError(file, f"{pre}.random.n", n, f"the number of samples, an integer from 1 to {MAX_CASES}")
                random_ = random_ or {"n": None, "vars": {}}
                random_["n"] = n
        for a, b in (("climb_rate", "flight_path_angle"), ("turn_rate", "bank")):
            if a in variables and b in variables:
                raise StudyError(file, f"{pre}.{variables[b]}.{b}", allowed=f"give either {a} or {b}, not both",
                                 has_value=False)
        n_grid = math.prod(len(v) for v in grid.values()) if grid else 1
        n_cases = n_grid * (random_["n"] if random_ else 1)
        if n_cases > MAX_CASES:
            raise StudyError(file, f"{pre}.grid", {k: len(v) for k, v in grid.items()},
                             f"{n_cases} cases; a study may have at most {MAX_CASES}")
        ac_vars = {}
        for v in variables:
            kind, info = _classify(file, v, v, inputs)
            if kind == "ac":
                ac_vars[v] = f"{info[0]}.{info[1].key}"
        gspec = {"name": gname, "description": str(g.get("description", "")), "compute": comp,
                 "aircraft": gac, "rpm_mode": grpm, "scas": gscas, "linearize": lin, "simulate": sim,
                 "fixed": fixed, "grid": grid, "random": random_, "aircraft_vars": ac_vars,
                 "aircraft_defaults": {v: _default_ac_value(gac_obj, canon) for v, canon in ac_vars.items()},
                 "power_available_hp": float(gac_obj.engine.power_max)}
        all_out = [c[0] for c in _group_output_catalogue(gspec, keep=None)]
        keep = g.get("keep", ["*"])
        if not isinstance(keep, list) or not all(isinstance(k, str) for k in keep):
            raise StudyError(file, f"{pre}.keep", keep, "a list of output-column patterns, e.g. ['power_*', 'theta_deg']")
        for k in keep:
            if not any(fnmatch.fnmatchcase(c, k) for c in all_out):
                raise StudyError(file, f"{pre}.keep", k, "matches no output of this group; outputs are "
                                 + _short_list(all_out))
        gspec["keep"] = list(keep)
        groups.append(gspec)
    # aircraft variables named by any group become columns of every row (value used in the case)
    for gspec in groups:
        for var, canon in ((v, c) for gg in groups for v, c in gg["aircraft_vars"].items()):
            if var not in gspec["aircraft_defaults"]:
                ac = _group_aircraft_for_defaults(gspec)
                gspec["aircraft_defaults"][var] = _default_ac_value(ac, canon)
    return {"format": FORMAT, "name": name, "description": desc, "seed": seed, "batch_size": bsize,
            "inputs": inputs, "groups": groups,
            "aircraft_columns": {v: c for g in groups for v, c in g["aircraft_vars"].items()}}


def _flatten_sections(table):
    """TOML reads an unquoted ``mass.weight = 8000`` as a table ``mass = {weight = 8000}``; give
    such tables (keyed by an aircraft-file section) back their dotted names."""
    from helidyn.config.schema import SECTIONS

    out = {}
    for k, v in table.items():
        if k in SECTIONS and isinstance(v, dict):
            for kk, vv in v.items():
                out[f"{k}.{kk}"] = vv
        else:
            out[k] = v
    return out


def _group_aircraft_for_defaults(gspec):
    from helidyn.config.loader import load_aircraft

    return load_aircraft(gspec["aircraft"]["source"])


def _default_ac_value(ac, canon):
    v = ac.get(canon)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v


def _short_list(names, n=24):
    names = list(names)
    return ", ".join(names[:n]) + (f", ... ({len(names)} in all)" if len(names) > n else "")


def _simulate_spec(file, key, t, hist_cols):
    from helidyn.units import parse_quantity

    if not isinstance(t, dict):
        raise StudyError(file, key, t, "a table with duration, dt, metrics, history")
    _check_keys(file, key, t, ("duration", "dt", "metrics", "history"))

    def seconds(k, default):
        v = t.get(k, default)
        try:
            s = parse_quantity(v, "time", "s") if isinstance(v, (str, int, float)) and not isinstance(v, bool) else None
        except ValueError as exc:
            raise StudyError(file, f"{key}.{k}", v, f"a time in s: {exc}") from None
        if s is None or not s > 0 or not math.isfinite(s):
            raise StudyError(file, f"{key}.{k}", v, "a time > 0 (s)")
        return s
    duration = seconds("duration", 10.0)
    dt = seconds("dt", 0.01)
    if dt > duration:
        raise StudyError(file, f"{key}.dt", t.get("dt"), f"a step not longer than the duration ({duration:g} s)")
    if duration / dt > 10_000_000:
        raise StudyError(file, f"{key}.dt", t.get("dt"), "at most 1e7 steps per simulation")
    metrics = t.get("metrics", list(DEFAULT_METRICS))
    if not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics):
        raise StudyError(file, f"{key}.metrics", metrics, "a list of time-history column names")
    if hist_cols is not None:
        for m in metrics:
            if m not in hist_cols or m == "t":
                raise StudyError(file, f"{key}.metrics", m, "not a time-history column; columns are "
                                 + _short_list(c for c in hist_cols if c != "t"))
    history = t.get("history", [])
    if not isinstance(history, list) or not all(isinstance(m, str) for m in history):
        raise StudyError(file, f"{key}.history", history, "a list of time-history column names or patterns")
    hist = []
    if history:
        if hist_cols is None:       # pragma: no cover - see _history_columns
            hist = list(history)
        else:
            for pat in history:
                hits = [c for c in hist_cols if fnmatch.fnmatchcase(c, pat)]
                if not hits:
                    raise StudyError(file, f"{key}.history", pat, "matches no time-history column; columns are "
                                     + _short_list(hist_cols))
                hist += [c for c in hits if c not in hist]
            if "t" not in hist:
                hist.insert(0, "t")
    return {"duration": duration, "dt": dt, "metrics": list(dict.fromkeys(metrics)), "history": hist}


def _group_output_catalogue(g, keep="spec"):
    cols = list(_trim_columns())
    if "linearize" in g["compute"]:
        cols += _linearize_columns()
    if "modes" in g["compute"]:
        cols += _modes_columns()
    if "simulate" in g["compute"]:
        cols += _simulate_columns(g["simulate"]["metrics"])
    patterns = g.get("keep") if keep == "spec" else keep
    if patterns is None:
        return cols
    return [c for c in cols if c[0] == "trim_success" or any(fnmatch.fnmatchcase(c[0], p) for p in patterns)]


# ----------------------------------------------------------------------------- case expansion
def _stream(seed, *words):
    """An independent random stream for (seed, words...): crc32 keeps it stable across runs."""
    key = [int(seed)] + [zlib.crc32(str(w).encode()) for w in words]
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(key)))


def _derived_seed(seed, group, sample):
    ss = np.random.SeedSequence([int(seed), zlib.crc32(group.encode()), zlib.crc32(b"turbulence"), int(sample)])
    return int(ss.generate_state(1, np.uint64)[0] & np.uint64(2 ** 63 - 1))


def _draw(rng, d, n):
    kind = d["distribution"]
    if kind == "uniform":
        return [float(v) for v in rng.uniform(d["low"], d["high"], n)]
    if kind == "normal":
        return [float(v) for v in rng.normal(d["mean"], d["std"], n)]
    if kind == "triangular":
        return [float(v) for v in rng.triangular(d["low"], d["mode"], d["high"], n)]
    if kind == "integers":
        return [int(v) for v in rng.integers(d["low"], d["high"], n, endpoint=True)]
    idx = rng.choice(len(d["values"]), size=n, p=d.get("weights"))
    return [d["values"][int(i)] for i in idx]


def _expand(spec):
    cases = []
    k = 0
    for g in spec["groups"]:
        grid_vars = list(g["grid"])
        points = list(itertools.product(*(g["grid"][v] for v in grid_vars))) if grid_vars else [()]
        rnd = g["random"]
        n = rnd["n"] if rnd else 1
        samples = {v: _draw(_stream(spec["seed"], g["name"], v), d, n) for v, d in (rnd["vars"].items() if rnd else ())}
        sim = g["simulate"] is not None
        for gi, point in enumerate(points):
            for s in range(n):
                vals = dict(CONDITION_DEFAULTS)
                for v in spec["aircraft_columns"]:
                    vals[v] = g["aircraft_defaults"].get(v)
                vals.update({"input": "none", "turbulence": "off", "turbulence_seed": None} if sim else
                            {"input": None, "turbulence": None, "turbulence_seed": None})
                vals.update(g["fixed"])
                vals.update(zip(grid_vars, point))
                vals.update({v: samples[v][s] for v in samples})
                if sim and vals["turbulence"] != "off" and vals["turbulence_seed"] is None:
                    vals["turbulence_seed"] = _derived_seed(spec["seed"], g["name"], s)
                idx = gi * n + s
                cases.append(Case(k, f"{g['name']}-{idx:06d}", g["name"], idx, gi, s if rnd else None, vals))
                k += 1
    return cases


# ----------------------------------------------------------------------------- schema
def _pa_type(t):
    import pyarrow as pa

    return {"f8": pa.float64(), "i8": pa.int64(), "bool": pa.bool_(), "str": pa.string(),
            "list<f8>": pa.list_(pa.float64()), "list<str>": pa.list_(pa.string())}[t]


def _input_catalogue(spec):
    from helidyn.config.schema import lookup

    cols = []
    for name, c in CONDITIONS.items():
        cols.append((c.column, "str" if c.column == "lateral" else "f8", c.unit, f"flight condition {name}"))
    for var, canon in spec["aircraft_columns"].items():
        section, prm = lookup(canon)
        t = {"str": "str", "int": "i8"}.get(prm.kind, "f8")
        cols.append((var, t, prm.unit, f"aircraft parameter {canon} ({prm.name})"))
    cols += [("input", "str", "", "named pilot input"), ("turbulence", "str", "", "Dryden severity"),
             ("turbulence_seed", "i8", "", "turbulence seed")]
    return cols


_BOOK_FIRST = [("case", "i8", "", "case number in study order"), ("case_id", "str", "", "group-index"),
               ("group", "str", "", "group name"), ("index", "i8", "", "case number within the group"),
               ("grid_index", "i8", "", "grid point within the group"),
               ("sample", "i8", "", "random sample (null without [random])"),
               ("success", "bool", "", "every stage succeeded"),
               ("stage", "str", "", "stage that failed (null on success)"),
               ("message", "str", "", "ok, or the first failure")]
_BOOK_LAST = [("session", "i8", "", "run session that computed the case (0 = first run)"),
              ("t_case_s", "f8", "s", "wall time of the case"), ("t_trim_s", "f8", "s", "wall time of the trim"),
              ("t_linearize_s", "f8", "s", "wall time of linearization and modes"),
              ("t_simulate_s", "f8", "s", "wall time of the simulation")]


def _catalogue(spec):
    out, seen = [], set()
    for g in spec["groups"]:
        for c in _group_output_catalogue(g):
            if c[0] not in seen:
                seen.add(c[0])
                out.append(c)
    return _BOOK_FIRST + _input_catalogue(spec) + out + _BOOK_LAST


def _schema(spec):
    import pyarrow as pa

    fields = [pa.field(n, _pa_type(t), metadata={"unit": u, "description": d}) for n, t, u, d in _catalogue(spec)]
    return pa.schema(fields, metadata={"helidyn_study": spec["name"], "format": FORMAT})


# ----------------------------------------------------------------------------- worker side
_CONTEXTS: dict = {}
_CONTEXT_BY_ID: dict = {}


class _Context:
    """What a worker needs to compute cases of one study (built once per process and study)."""

    def __init__(self, spec):
        self.spec = spec
        self.groups = {g["name"]: g for g in spec["groups"]}
        self.columns = {g["name"]: {c[0] for c in _group_output_catalogue(g)} for g in spec["groups"]}


def _context(spec):
    # the same spec object serves every case of a batch or an in-process run: look it up by
    # identity first (holding the object, so its id cannot be reused), by content otherwise
    hit = _CONTEXT_BY_ID.get(id(spec))
    if hit is not None and hit[0] is spec:
        return hit[1]
    key = json.dumps(spec, sort_keys=True)
    ctx = _CONTEXTS.get(key)
    if ctx is None:
        if len(_CONTEXTS) > 8:
            _CONTEXTS.clear()
        ctx = _CONTEXTS[key] = _Context(spec)
    if len(_CONTEXT_BY_ID) > 8:
        _CONTEXT_BY_ID.clear()
    _CONTEXT_BY_ID[id(spec)] = (spec, ctx)
    return ctx


@functools.lru_cache(maxsize=256)
def _aircraft(source, sha256, overrides):
    # Aircraft objects are immutable, so sharing one between the cases that use the same
    # overrides cannot change a result; it saves re-validating the configuration.  The file's
    # hash is part of the key: a long-lived worker may serve a later study after the file changed.
    from helidyn.config.loader import load_aircraft

    ac = load_aircraft(source)
    return ac.replace(dict(overrides)) if overrides else ac


@functools.lru_cache(maxsize=16)
def _scas(source, sha256):
    from helidyn.model.scas import load_scas

    return load_scas(source)


class _Interrupted(KeyboardInterrupt):
    """A stop request that reached a simulation (its own signal handler turned it into a result).

    The study's own runners call :func:`compute_case` off the main thread, where simulate()
    leaves the signals alone; this is for a caller that computes cases on its main thread."""


def compute_case(spec: dict, case: dict) -> tuple[dict, dict | None]:
    """Compute one case (a :meth:`Case.to_dict`) of a normalised study spec.

    Returns the result row (column -> value, see the module doc) and the kept time history
    (column -> array) or None.  Never raises for a problem of the case itself: the row then
    has ``success = False``, the ``stage`` and the ``message``.
    """
    ctx = _context(spec)
    g = ctx.groups[case["group"]]
    keep = ctx.columns[case["group"]]
    vals = case["values"]
    row = {k: case[k] for k in ("case", "case_id", "group", "index", "grid_index", "sample")}
    for name, c in CONDITIONS.items():
        row[c.column] = vals.get(name)
    for var in spec["aircraft_columns"]:
        row[var] = vals.get(var)
    for var in SIM_VARIABLES:
        row[var] = vals.get(var)
    out: dict = {}
    hist_out = None
    t_case = time.perf_counter()
    stage = "aircraft"
    try:
        from helidyn.model.helicopter import Helicopter

        overrides = tuple((g["aircraft_vars"][v], vals[v]) for v in g["aircraft_vars"])
        ac = _aircraft(g["aircraft"]["source"], g["aircraft"]["sha256"], overrides)
        scas = _scas(g["scas"]["source"], g["scas"]["sha256"]) if g["scas"] else None
        heli = Helicopter(ac, rpm_mode=g["rpm_mode"], scas=scas,
                          temperature_deviation=float(vals["temperature_deviation"]))
        stage = "trim"
        t0 = time.perf_counter()
        tr = _trim_case(heli, vals, out)
        row["t_trim_s"] = time.perf_counter() - t0
        if not tr.success:
            return _finish(row, out, keep, False, "trim", tr.message, t_case), None
        if g["linearize"] is not None:
            stage = "linearize"
            t0 = time.perf_counter()
            _linearize_case(tr, g, out)
            row["t_linearize_s"] = time.perf_counter() - t0
        if g["simulate"] is not None:
            stage = "simulate"
            t0 = time.perf_counter()
            hist = _simulate_case(tr, ac, spec, g, vals, out)
            row["t_simulate_s"] = time.perf_counter() - t0
            if g["simulate"]["history"]:
                hist_out = {c: np.asarray(hist.data[c]) for c in g["simulate"]["history"]}
            if not hist.success:
                return _finish(row, out, keep, False, "simulate", hist.message, t_case), hist_out
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # a case's failure is a result, not the end of the study
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        msg = f"{type(exc).__name__}: {text}" if text else type(exc).__name__
        return _finish(row, out, keep, False, stage, msg, t_case), hist_out
    return _finish(row, out, keep, True, None, "ok", t_case), hist_out


def _finish(row, out, keep, success, stage, message, t_case):
    row.update({k: v for k, v in out.items() if k in keep})
    row["success"], row["stage"], row["message"] = bool(success), stage, str(message)
    row["t_case_s"] = time.perf_counter() - t_case
    return row


def _trim_case(heli, vals, out):
    from helidyn.analysis.trim import TrimCondition, trim
    from helidyn.units import DEG_PER_RAD

    internal = {}
    for name, c in CONDITIONS.items():
        if name in ("lateral", "temperature_deviation"):
            continue
        v = vals[name]
        internal[name] = None if v is None else float(v) * c.factor
    cond = TrimCondition(airspeed=internal["airspeed"], altitude=internal["altitude"],
                         climb_rate=internal["climb_rate"], flight_path_angle=internal["flight_path_angle"],
                         sideslip=internal["sideslip"], heading=internal["heading"],
                         turn_rate=internal["turn_rate"], bank=internal["bank"], lateral=vals["lateral"])
    tr = trim(heli, cond)
    out["trim_success"] = bool(tr.success)
    # an equilibrium that exists but is not flyable still has meaningful controls and power;
    # an unconverged iterate does not, so its numbers are left out (null)
    if not (math.isfinite(tr.max_residual) and tr.max_residual <= 1.0):
        out["max_residual"] = float(tr.max_residual) if math.isfinite(tr.max_residual) else None
        out["nfev"] = int(tr.nfev)
        return tr
    for k, v in tr.controls_in.items():
        out[f"{k}_in"] = float(v)
    for k, v in tr.controls_percent.items():
        out[f"{k}_pct"] = float(v)
    for k, v in tr.blade_angles_deg.items():
        out[f"{k}_deg"] = float(v)
    out["theta_deg"] = float(tr.attitude_deg["theta"])
    out["phi_deg"] = float(tr.attitude_deg["phi"])
    out["trim_sideslip_deg"] = float(tr.sideslip * DEG_PER_RAD)
    out["trim_turn_rate_deg_s"] = float(tr.turn_rate * DEG_PER_RAD)
    for k in ("a0", "a1s", "b1s", "a1", "b1"):
        out[f"{k}_deg"] = float(tr.flapping_deg[k])
    out["mu"] = float(tr.flapping_deg["mu"])
    out["power_hp"] = float(tr.power_hp["total"])
    out["power_mr_hp"] = float(tr.power_hp["main_rotor"])
    out["power_tr_hp"] = float(tr.power_hp["tail_rotor"])
    out["torque_mr_ftlb"] = float(tr.torque_ftlb["main_rotor"])
    out["torque_tr_ftlb"] = float(tr.torque_ftlb["tail_rotor"])
    out["thrust_lb"] = float(tr.torque_ftlb["thrust_lb"])
    out["tr_thrust_lb"] = float(tr.torque_ftlb["tail_rotor_thrust_lb"])
    out["max_residual"] = float(tr.max_residual)
    out["nfev"] = int(tr.nfev)
    return tr


def _linearize_case(tr, g, out):
    from helidyn.analysis.linearize import derivative_table, linearize_6dof, linearize_full

    model = g["linearize"]["model"]
    lm = linearize_6dof(tr) if model == "6dof" else linearize_full(tr)
    out["lin_model"] = model
    out["lin_states"] = [str(s) for s in lm.states]
    out["lin_A"] = [float(v) for v in np.ravel(lm.A)]
    out["lin_B"] = [float(v) for v in np.ravel(lm.B)]
    for k, (v, _unit) in derivative_table(lm).items():
        out[f"deriv_{k}"] = float(v)
    if "modes" in g["compute"]:
        from helidyn.analysis.modes import modes

        ms = modes(lm)
        out["mode_name"] = [m.name for m in ms]
        out["mode_real"] = [float(m.eigenvalue.real) for m in ms]
        out["mode_imag"] = [float(m.eigenvalue.imag) for m in ms]
        out["mode_wn"] = [float(m.wn) for m in ms]
        out["mode_zeta"] = [float(m.zeta) for m in ms]
        out["modes_max_real"] = max(out["mode_real"]) if ms else None
        out["modes_stable"] = bool(ms) and all(r < 0 for r in out["mode_real"])


def _simulate_case(tr, ac, spec, g, vals, out):
    from helidyn.model.controls import travel_ranges
    from helidyn.sim.inputs import ControlInputs
    from helidyn.sim.run import simulate

    sim = g["simulate"]
    inputs = None
    if vals["input"] not in (None, "none"):
        travel = {n: hi - lo for n, (lo, hi) in zip(("lon", "col", "lat", "ped"), travel_ranges(ac))}
        ctl = {}
        for name, terms in spec["inputs"][vals["input"]].items():
            parts = [_make_input(t, travel[name]) for t in terms]
            ctl[name] = parts[0] if len(parts) == 1 else sum(parts[1:], parts[0])
        inputs = ControlInputs(**ctl)
    turb = None
    if vals["turbulence"] not in (None, "off"):
        from helidyn.environment.turbulence import DrydenTurbulence

        turb = DrydenTurbulence.for_aircraft(ac, sim["dt"], seed=int(vals["turbulence_seed"]),
                                             severity=vals["turbulence"])
    hist = simulate(tr, sim["duration"], inputs=inputs, dt=sim["dt"], turbulence=turb)
    if not hist.success and hist.message.startswith("interrupted"):
        # simulate() turned SIGINT/SIGTERM into an early end; that is a stop of the study,
        # not a result of this case
        raise _Interrupted(hist.message)
    out["sim_success"] = bool(hist.success)
    out["sim_message"] = hist.message
    out["sim_t_end_s"] = float(hist.data["t"][-1])
    out["sim_clipped_samples"] = int(hist.meta.get("clipped_control_samples", 0))
    for m in sim["metrics"]:
        x = np.asarray(hist.data[m], dtype=float)
        out[f"sim_{m}_min"] = float(np.min(x))
        out[f"sim_{m}_max"] = float(np.max(x))
        out[f"sim_{m}_mean"] = float(np.mean(x))
        out[f"sim_{m}_std"] = float(np.std(x))
        out[f"sim_{m}_final"] = float(x[-1])
    return hist


def run_batch(spec: dict, cases: list[dict]) -> list[tuple[dict, dict | None]]:
    """The Dask task: compute a batch of independent cases (each as :func:`compute_case`)."""
    return [compute_case(spec, c) for c in cases]


# ----------------------------------------------------------------------------- storage
def _need_pyarrow():
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise ImportError("helidyn studies write Parquet with pyarrow, which is not installed: "
                          "pip install 'helidyn[study]'") from None


def _atomic_write_bytes(path: Path, data: bytes):
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _write_json(path: Path, obj):
    _atomic_write_bytes(path, (json.dumps(obj, indent=1, default=str) + "\n").encode())


def _write_parquet(path: Path, table):
    import pyarrow.parquet as pq

    tmp = path.with_name(path.name + ".tmp")
    pq.write_table(table, tmp, compression="zstd")
    with open(tmp, "rb+") as f:
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _part_files(out: Path):
    d = out / "results"
    return sorted(d.glob("part-*.parquet")) if d.is_dir() else []


def _completed(out: Path):
    """case_id -> (success, stage) of the rows on disk; a later part supersedes an earlier one."""
    import pyarrow.parquet as pq

    done = {}
    for p in _part_files(out):
        t = pq.read_table(p, columns=["case_id", "success", "stage"])
        for cid, ok, st in zip(t.column("case_id").to_pylist(), t.column("success").to_pylist(),
                               t.column("stage").to_pylist()):
            done[cid] = (ok, st)
    return done


def load_results(output_dir: str | Path, bookkeeping: bool = True):
    """All result rows of a study directory as a pyarrow Table, one row per case, in study order.

    Read from the part files, so it works on an unfinished study too.  A case computed again
    (``resume_study(retry_failed=True)``) appears once, with its latest result.
    ``bookkeeping=False`` drops :data:`BOOKKEEPING_COLUMNS` (what is left is deterministic).
    """
    _need_pyarrow()
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = Path(output_dir)
    study = _study_of(out)
    schema = study.schema()
    parts = [pq.read_table(p, schema=schema) for p in _part_files(out)]
    if not parts:
        table = schema.empty_table()
    else:
        table = pa.concat_tables(parts)
        ids = table.column("case_id").to_pylist()
        last = {cid: i for i, cid in enumerate(ids)}
        if len(last) != len(ids):
            table = table.take(sorted(last.values()))
        table = table.sort_by([("case", "ascending")])
    if not bookkeeping:
        table = table.select([c for c in table.column_names if c not in BOOKKEEPING_COLUMNS])
    return table


def _study_of(out: Path) -> Study:
    p = out / "study.json"
    if not p.is_file():
        raise _missing(str(out), "study.json", "not a study output directory (no study.json); "
                       "start one with run_study / helidyn study run FILE --output DIR")
    d = json.loads(p.read_text())
    if d.get("spec", {}).get("format") != FORMAT:
        raise StudyError(str(p), "format", d.get("spec", {}).get("format"), f"this helidyn reads {FORMAT}")
    return Study(d["spec"], d.get("source", "<dict>"), d.get("text"))


def _check_sources(study: Study, label):
    """An aircraft or SCAS file edited since the study started would make a resumed study mix two models."""
    for g in study.spec["groups"]:
        for what in ("aircraft", "scas"):
            s = g[what]
            if s and s.get("sha256"):
                if not Path(s["source"]).is_file():
                    raise StudyError(label, f"group.{g['name']}.{what}", s["source"], "the file is gone")
                if _file_sha(s["source"]) != s["sha256"]:
                    raise StudyError(label, f"group.{g['name']}.{what}", s["source"],
                                     "the file changed since the study started; results would mix two "
                                     "configurations (start a new study)")


class _Lock:
    """One writer per output directory; a lock left by a killed run (dead pid) is taken over."""

    def __init__(self, out: Path):
        self.path = out / ".lock"
        self.held = False

    def __enter__(self):
        me = f"{socket.gethostname()} {os.getpid()}"
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                try:
                    host, pid = self.path.read_text().split()
                    alive = host != socket.gethostname() or _pid_alive(int(pid))
                except (OSError, ValueError):
                    alive = False
                if alive:
                    raise StudyError(str(self.path.parent), "lock", self.path.read_text().strip(),
                                     "another run is writing this study directory (host pid); wait for it or "
                                     "stop it") from None
                self.path.unlink(missing_ok=True)
                continue
            with os.fdopen(fd, "w") as f:
                f.write(me)
            self.held = True
            return self
        raise StudyError(str(self.path.parent), "lock", str(self.path), "could not take the lock")

    def __exit__(self, *exc):
        if self.held:
            self.path.unlink(missing_ok=True)
        return False


def _pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


# ----------------------------------------------------------------------------- progress
@dataclass
class ProgressInfo:
    """State of a running study: counts include earlier sessions; rate and ETA this session's."""
    done: int
    failed: int
    total: int
    computed: int          # cases computed in this session
    remaining: int         # cases still to compute in this session
    elapsed_s: float
    rate: float            # cases/s in this session
    eta_s: float           # s, inf when unknown


def _fmt_s(s):
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class ProgressPrinter:
    """Default progress display on stderr: one line rewritten in place on a terminal,
    a line every ``interval_s`` otherwise (logs, CI)."""

    def __init__(self, stream=None, interval_s=None):
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.interval = interval_s if interval_s is not None else (0.2 if self.tty else 10.0)
        self._last = -math.inf
        self._shown = False

    def __call__(self, p: ProgressInfo, final=False):
        now = time.monotonic()
        if not final and now - self._last < self.interval:
            return
        self._last = now
        line = (f"  {p.done}/{p.total} cases done, {p.failed} failed; {p.rate:.1f} cases/s, "
                f"ETA {_fmt_s(p.eta_s) if p.remaining else '0:00'}")
        if self.tty:
            self.stream.write("\r" + line + "\x1b[K" + ("\n" if final else ""))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
        self._shown = True


# ----------------------------------------------------------------------------- running
@dataclass
class StudyRun:
    """Outcome of :func:`run_study` / :func:`resume_study`."""
    output_dir: str
    name: str
    n_cases: int
    n_done_before: int          # rows already on disk when this session started
    n_computed: int             # cases computed by this session
    n_done: int                 # cases with a result now
    n_failed: int               # of those, unsuccessful
    seconds: float
    rate: float                 # cases/s of this session
    executor: str               # "in-process", "LocalCluster (2 workers)", "scheduler tcp://..."
    batch_size: int
    complete: bool
    results_path: str | None = None
    summary: "Summary | None" = None
    failures: list = field(default_factory=list)   # (case_id, stage, message), first few

    @property
    def n_missing(self):
        return self.n_cases - self.n_done

    def results(self, bookkeeping=True):
        return load_results(self.output_dir, bookkeeping=bookkeeping)

    def describe(self):
        s = (f"study {self.name!r}: {self.n_done}/{self.n_cases} cases done, {self.n_failed} failed; this session "
             f"computed {self.n_computed} in {self.seconds:.1f} s ({self.rate:.1f} cases/s, {self.executor})")
        if not self.complete:
            s += f"; {self.n_missing} missing: resume with 'helidyn study resume {self.output_dir}'"
        return s


def _cpu_count():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:      # pragma: no cover - not Linux
        return os.cpu_count() or 1


def run_study(study: str | Path | Mapping | Study, output_dir: str | Path | None = None, *, scheduler=None,
              workers: int | None = None, progress: bool | Callable | None = True, batch_size: int | None = None,
              max_cases: int | None = None, overwrite: bool = False, flush_every: int | None = None,
              flush_seconds: float = 2.0, summary: bool = True) -> StudyRun:
    """Run a study (a path, built-in name, dict or :class:`Study`) into ``output_dir``.

    ``output_dir`` defaults to ``out/study/<name>``.  A directory already holding the *same*
    study continues it (like :func:`resume_study`); a different study there is an error unless
    ``overwrite`` (which deletes the earlier study's files, and only those).

    Where cases run: ``scheduler=None`` chooses — in-process when ``workers == 0`` or, with
    ``workers`` not given, when the estimated work is below ~15 s (a cluster would not pay for
    its start-up, see bench/study_bench.py), else a LocalCluster of ``workers`` processes
    (default: one per core) on 127.0.0.1.  ``scheduler`` may also be
    ``"inprocess"``, ``"local"`` (always a LocalCluster), a Dask scheduler address
    (``"tcp://127.0.0.1:8786"``), a ``distributed.Client`` or a cluster object.

    ``batch_size`` cases make one Dask task (default from the study or from the estimated cost:
    tasks of about 0.25 s, at least four per worker).  Finished rows are written as a part file
    once ``flush_every`` have gathered (default: a batch, at least 20) or ``flush_seconds``
    have passed.  ``max_cases`` computes at most that many of the missing cases and stops
    (the rest is for a later :func:`resume_study`).  ``progress``: True prints progress to
    stderr, a callable receives :class:`ProgressInfo`, False/None is silent.  ``summary``
    writes the plots and statistics (:func:`summarize`) when the study is complete.

    Ctrl-C or SIGTERM stops the run after writing every finished case; KeyboardInterrupt is
    then raised.
    """
    _need_pyarrow()
    st = load_study(study)
    out = Path(output_dir) if output_dir is not None else Path("out") / "study" / st.name
    out.mkdir(parents=True, exist_ok=True)
    sj = out / "study.json"
    if sj.is_file():
        try:
            old = _study_of(out)
        except (StudyError, ValueError, KeyError):
            old = None
        if old is not None and old.hash == st.hash and not overwrite:
            return _execute(old, out, scheduler, workers, progress, batch_size, max_cases, False, flush_every,
                            flush_seconds, summary)
        if not overwrite:
            raise StudyError(str(out), "output", str(out), "holds another study"
                             + (f" ({old.name!r})" if old else "") + "; choose another directory or overwrite")
        _clear(out)
    elif _part_files(out):
        if not overwrite:
            raise StudyError(str(out), "output", str(out), "holds study results without study.json; "
                             "choose another directory or overwrite")
        _clear(out)
    _write_json(sj, {"spec": st.spec, "source": st.source, "text": st.text, "hash": st.hash})
    if st.text is not None:
        _atomic_write_bytes(out / "study.toml", st.text.encode())
    _write_json(out / "manifest.json", {"format": FORMAT, "study": st.name, "study_hash": st.hash,
                                        "n_cases": st.n_cases, "created": _now(), "sessions": [], "parts": [],
                                        "complete": False})
    return _execute(st, out, scheduler, workers, progress, batch_size, max_cases, False, flush_every,
                    flush_seconds, summary)


def resume_study(output_dir: str | Path, *, scheduler=None, workers: int | None = None,
                 progress: bool | Callable | None = True, batch_size: int | None = None,
                 max_cases: int | None = None, retry_failed: bool = False, flush_every: int | None = None,
                 flush_seconds: float = 2.0, summary: bool = True) -> StudyRun:
    """Continue the study in ``output_dir``: compute only the cases without a result on disk.

    Cases lost with a worker (stage ``"worker"``) count as missing; with ``retry_failed``
    every unsuccessful case is computed again.  Other arguments as :func:`run_study`.
    """
    _need_pyarrow()
    out = Path(output_dir)
    st = _study_of(out)
    _check_sources(st, str(out / "study.json"))
    return _execute(st, out, scheduler, workers, progress, batch_size, max_cases, retry_failed, flush_every,
                    flush_seconds, summary)


def _clear(out: Path):
    import shutil

    for name in ("study.json", "study.toml", "manifest.json", "results.parquet"):
        (out / name).unlink(missing_ok=True)
    for d in ("results", "histories", "summary"):
        shutil.rmtree(out / d, ignore_errors=True)


def _now():
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


class _SigTerm:
    """SIGTERM -> KeyboardInterrupt in the driver, so a terminated run writes what it finished."""

    def __enter__(self):
        self.old = None
        if threading.current_thread() is threading.main_thread():
            self.old = signal.signal(signal.SIGTERM, self._raise)
        return self

    @staticmethod
    def _raise(signum, frame):
        raise KeyboardInterrupt("SIGTERM")

    def __exit__(self, *exc):
        if self.old is not None:
            signal.signal(signal.SIGTERM, self.old)
        return False


class _Executor:
    """Runs batches of cases and yields ``(batch, results)`` as they finish."""
    description = ""

    def run(self, spec, batches):
        raise NotImplementedError

    def close(self):
        pass


class _InProcess(_Executor):
    """Cases one after another in this process, on one daemon thread.

    Not on the main thread on purpose: helidyn.sim.run.simulate takes over SIGINT/SIGTERM while
    it runs in the main thread (to end its own run early), so a stop request would reach the
    simulation instead of the study driver.  Off the main thread simulate leaves the signals
    alone; the driver, waiting here, gets them at once and stops after writing what finished.
    The case running at that moment is abandoned (a daemon thread does not hold up the exit) and
    computed again on resume.
    """
    description = "in-process"

    def run(self, spec, batches):
        import queue

        cases = [c for b in batches for c in b]
        results: queue.Queue = queue.Queue(maxsize=64)
        stop = threading.Event()

        def work():
            for c in cases:
                if stop.is_set():
                    return
                try:
                    item = (c, compute_case(spec, c), None)
                except BaseException as exc:      # _Interrupted or a bug outside a case's own try
                    item = (c, None, exc)
                while not stop.is_set():
                    try:
                        results.put(item, timeout=0.2)
                        break
                    except queue.Full:
                        continue
                if item[2] is not None:
                    return

        th = threading.Thread(target=work, name="helidyn-study-inprocess", daemon=True)
        th.start()
        try:
            for _ in cases:
                while True:
                    try:
                        c, res, exc = results.get(timeout=0.2)
                        break
                    except queue.Empty:
                        if not th.is_alive() and results.empty():
                            raise RuntimeError("the in-process worker thread ended early") from None
                if exc is not None:
                    raise exc
                yield [c], [res]                      # one case at a time: finer progress and flushing
        finally:
            stop.set()


class _Dask(_Executor):
    def __init__(self, scheduler, workers):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ImportError("running a study on a Dask cluster needs dask.distributed: "
                              "pip install 'helidyn[study]' (or scheduler='inprocess')") from None
        import logging

        self.cluster = None
        self.own_client = True
        self.n = None
        if scheduler is not None and hasattr(scheduler, "submit") and hasattr(scheduler, "gather"):
            self.client, self.own_client = scheduler, False
            self.description = f"scheduler {getattr(getattr(scheduler, 'scheduler', None), 'address', '?')}"
        elif scheduler is not None and hasattr(scheduler, "scheduler_address"):
            self.client = Client(scheduler)
            self.description = f"cluster {scheduler.scheduler_address}"
        elif isinstance(scheduler, str) and scheduler != "local":
            try:
                self.client = Client(scheduler, timeout=10)
            except (OSError, TimeoutError, ValueError) as exc:
                raise StudyError("", "scheduler", scheduler, f"cannot connect to the Dask scheduler: {exc}") from None
            self.description = f"scheduler {scheduler}"
        else:
            n = workers or _cpu_count()
            # processes, one thread each: the model core holds the GIL, so threads would not run in parallel
            self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                        dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
            self.n = n
            self.description = f"LocalCluster ({n} worker{'s' if n != 1 else ''})"
        self.futures = []

    @property
    def n_workers(self):
        if self.n is not None:
            return self.n
        try:
            return max(1, len(self.client.scheduler_info(n_workers=-1)["workers"]))
        except TypeError:       # pragma: no cover - older distributed without n_workers
            return max(1, len(self.client.scheduler_info()["workers"]))
        except Exception:       # pragma: no cover
            return 1

    def run(self, spec, batches):
        from distributed import as_completed

        token = f"{spec['name']}-{os.getpid()}-{time.time_ns()}"
        fut_batch = {}
        # the spec goes to the workers once, not pickled into every task (in a list: scatter
        # would spread a bare dict's values)
        spec_f = self.client.scatter([spec], broadcast=True, hash=False)[0]
        self.futures.append(spec_f)
        for i, b in enumerate(batches):
            f = self.client.submit(run_batch, spec_f, b, key=f"helidyn-study-{token}-{i}", pure=False, retries=0)
            fut_batch[f.key] = b
            self.futures.append(f)
        for f in as_completed([f for f in self.futures if f.key in fut_batch]):
            b = fut_batch[f.key]
            try:
                res = f.result()
            except Exception as exc:       # the task (not a case) failed: worker lost, cancelled, ...
                msg = f"{type(exc).__name__}: {str(exc).strip().splitlines()[0] if str(exc).strip() else ''}"
                res = [(_failure_row(spec, c, "worker", msg), None) for c in b]
            f.release()
            yield b, res

    def close(self):
        try:
            if self.futures:
                self.client.cancel(self.futures)
        except Exception:       # pragma: no cover - the cluster may already be gone
            pass
        if self.own_client:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def _failure_row(spec, case, stage, message):
    row = {k: case[k] for k in ("case", "case_id", "group", "index", "grid_index", "sample")}
    for name, c in CONDITIONS.items():
        row[c.column] = case["values"].get(name)
    for var in list(spec["aircraft_columns"]) + list(SIM_VARIABLES):
        row[var] = case["values"].get(var)
    row.update({"success": False, "stage": stage, "message": message})
    return row


def _check_where(scheduler, workers):
    """Refuse contradictory or malformed scheduler/workers before anything is started."""
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool) or workers < 0):
        raise StudyError("", "workers", workers, "an integer >= 0 (0: in-process)")
    if isinstance(scheduler, str) and not scheduler:
        raise StudyError("", "scheduler", scheduler, "a Dask scheduler address, 'local' or 'inprocess'")
    if (scheduler is not None and workers is not None
            and not (isinstance(scheduler, str) and scheduler in ("local", "inprocess", "serial"))):
        raise StudyError("", "workers", workers, "sets the size of a local cluster; a given scheduler has its own "
                         "workers")


def _choose_executor(st: Study, todo, scheduler, workers):
    if isinstance(scheduler, str) and scheduler in ("inprocess", "serial"):
        return _InProcess()
    if scheduler is None:
        if workers == 0:
            return _InProcess()
        est = sum(_estimate(st.spec["groups"][_group_index(st.spec, c.group)]) for c in todo)
        if workers is None and est < _INPROCESS_BELOW_S:
            return _InProcess()
    return _Dask(scheduler, workers)


def _batch_size(st: Study, todo, n_workers, requested):
    if requested is not None:
        if not isinstance(requested, int) or isinstance(requested, bool) or requested < 1:
            raise StudyError("", "batch_size", requested, "an integer >= 1")
        return requested
    if st.spec.get("batch_size"):
        return st.spec["batch_size"]
    if not todo:
        return 1
    est = sum(_estimate(st.spec["groups"][_group_index(st.spec, c.group)]) for c in todo) / len(todo)
    b = max(1, math.ceil(_TASK_TARGET_S / max(est, 1e-6)))
    b = min(b, max(1, math.ceil(len(todo) / (4 * n_workers))))
    return min(b, 1000)


def _execute(st: Study, out: Path, scheduler, workers, progress, batch_size, max_cases, retry_failed,
             flush_every, flush_seconds, want_summary) -> StudyRun:
    import pyarrow as pa

    if max_cases is not None and (not isinstance(max_cases, int) or isinstance(max_cases, bool) or max_cases < 0):
        raise StudyError("", "max_cases", max_cases, "an integer >= 0")
    _check_where(scheduler, workers)
    show = ProgressPrinter() if progress is True else (progress if callable(progress) else None)
    schema = st.schema()
    cases = st.cases()
    with _Lock(out):
        for tmp in list(out.glob("*.tmp")) + list((out / "results").glob("*.tmp")) + list((out / "histories").glob("*.tmp")):
            tmp.unlink(missing_ok=True)           # left by a killed run; never complete files
        done = _completed(out)
        redo = {cid for cid, (ok, stage) in done.items() if stage == "worker" or (retry_failed and not ok)}
        todo = [c for c in cases if c.case_id not in done or c.case_id in redo]
        n_done_before = len(done) - len(redo & set(done))
        if max_cases is not None:
            todo = todo[:max_cases]
        manifest_path = out / "manifest.json"
        manifest = json.loads(manifest_path.read_text()) if manifest_path.is_file() else {
            "format": FORMAT, "study": st.name, "study_hash": st.hash, "n_cases": st.n_cases,
            "created": _now(), "sessions": [], "parts": [], "complete": False}
        session = len(manifest["sessions"])
        t0 = time.perf_counter()
        executor = _InProcess() if not todo else _choose_executor(st, todo, scheduler, workers)
        start_s = time.perf_counter() - t0
        nw = executor.n_workers if isinstance(executor, _Dask) else 1
        bsize = _batch_size(st, todo, nw, batch_size)
        flush_n = flush_every if flush_every is not None else max(bsize, 20)
        sess = {"session": session, "started": _now(), "executor": executor.description,
                "executor_start_s": round(start_s, 3), "batch_size": bsize, "to_compute": len(todo),
                "computed": 0, "status": "running", "host": socket.gethostname()}
        manifest["sessions"].append(sess)
        _write_json(manifest_path, manifest)
        (out / "results").mkdir(exist_ok=True)
        part_no = max([int(p.stem.split("-")[1]) for p in _part_files(out)], default=-1) + 1
        buffer: list = []
        failures: list = []
        n_failed = sum(1 for cid, (ok, _s) in done.items() if not ok and cid not in redo)
        n_done = n_done_before
        computed = 0
        t_start = time.perf_counter()
        last_flush = time.monotonic()
        status = "interrupted"

        def info():
            el = time.perf_counter() - t_start
            rate = computed / el if el > 0 else 0.0
            rem = len(todo) - computed
            return ProgressInfo(n_done, n_failed, st.n_cases, computed, rem, el, rate,
                                rem / rate if rate > 0 else (0.0 if rem == 0 else math.inf))

        def flush():
            nonlocal buffer, part_no, last_flush
            last_flush = time.monotonic()
            if not buffer:
                return
            for r in buffer:
                r["session"] = session
            path = out / "results" / f"part-{part_no:06d}.parquet"
            _write_parquet(path, pa.Table.from_pylist(buffer, schema=schema))
            manifest["parts"].append({"file": f"results/{path.name}", "rows": len(buffer), "session": session})
            sess["computed"] = computed
            _write_json(manifest_path, manifest)
            part_no += 1
            buffer = []

        batches = [[c.to_dict() for c in todo[i:i + bsize]] for i in range(0, len(todo), bsize)]
        try:
            with _SigTerm():
                for _b, results in executor.run(st.spec, batches):
                    for row, hist in results:
                        if hist is not None:
                            _write_history(out, row, hist, st)
                        buffer.append(row)
                        computed += 1
                        n_done += 1
                        if not row["success"]:
                            n_failed += 1
                            if len(failures) < 20:
                                failures.append((row["case_id"], row["stage"], row["message"]))
                    if len(buffer) >= flush_n or time.monotonic() - last_flush >= flush_seconds:
                        flush()
                    if show:
                        show(info())
            status = "complete" if n_done >= st.n_cases else "stopped"
        except KeyboardInterrupt:
            status = "interrupted"
            raise
        except BaseException as exc:
            status = f"error: {type(exc).__name__}: {exc}"
            raise
        finally:
            flush()
            executor.close()
            sess.update({"status": status, "computed": computed, "ended": _now(),
                         "seconds": round(time.perf_counter() - t_start, 3)})
            manifest["complete"] = n_done >= st.n_cases
            _write_json(manifest_path, manifest)
            if show and todo:
                show(info(), final=True) if isinstance(show, ProgressPrinter) else show(info())
        seconds = time.perf_counter() - t_start
        results_path = None
        if n_done >= st.n_cases:
            results_path = out / "results.parquet"
            _write_parquet(results_path, load_results(out))
    run = StudyRun(str(out), st.name, st.n_cases, n_done_before, computed, n_done, n_failed, seconds,
                   computed / seconds if seconds > 0 else 0.0, executor.description, bsize,
                   n_done >= st.n_cases, str(results_path) if results_path else None, None, failures)
    if want_summary and run.complete:
        run.summary = summarize(out)
    return run


def _write_history(out: Path, row, hist, st: Study):
    import pyarrow as pa

    d = out / "histories"
    d.mkdir(exist_ok=True)
    table = pa.table({k: np.asarray(v, dtype=float) for k, v in hist.items()})
    table = table.replace_schema_metadata({"case_id": row["case_id"], "study": st.name,
                                           "turbulence_seed": str(row.get("turbulence_seed")),
                                           "input": str(row.get("input")), "success": str(row["success"]),
                                           "message": row["message"]})
    _write_parquet(d / f"{row['case_id']}.parquet", table)


def load_history(output_dir: str | Path, case_id: str) -> dict:
    """The kept time history of a case as ``{column: numpy array}`` (``t`` in s)."""
    import pyarrow.parquet as pq

    p = Path(output_dir) / "histories" / f"{case_id}.parquet"
    if not p.is_file():
        raise _missing(str(p), "history", "no time history for this case (is 'history' set in [group.simulate]?)")
    t = pq.read_table(p)
    return {n: t.column(n).to_numpy() for n in t.column_names}


# ----------------------------------------------------------------------------- summary
def mean_confidence_interval(values, confidence: float = 0.95) -> dict:
    """Mean, standard deviation (ddof 1), standard error and the Student-t confidence
    interval of the mean of ``values`` (NaNs ignored).  Keys: n, mean, std, sem, ci_low,
    ci_high, confidence.  With fewer than two values std, sem and the interval are NaN."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    n = int(x.size)
    mean = float(np.mean(x)) if n else math.nan
    if n < 2:
        return {"n": n, "mean": mean, "std": math.nan, "sem": math.nan, "ci_low": math.nan,
                "ci_high": math.nan, "confidence": confidence}
    from scipy.stats import t as student_t

    std = float(np.std(x, ddof=1))
    sem = std / math.sqrt(n)
    h = float(student_t.ppf(0.5 + confidence / 2.0, n - 1)) * sem
    return {"n": n, "mean": mean, "std": std, "sem": sem, "ci_low": mean - h, "ci_high": mean + h,
            "confidence": confidence}


@dataclass
class Summary:
    """What :func:`summarize` wrote: plot and table paths, the Monte Carlo statistics and a text."""
    output_dir: str
    files: list
    statistics: list           # dicts: group, grid_index, point, output, n, mean, std, sem, ci_low, ci_high
    text: str


def _columns_np(table, names):
    return {n: table.column(n).to_pylist() for n in names if n in table.column_names}


def summarize(output_dir: str | Path, confidence: float = 0.95) -> Summary:
    """Plots and statistics of a study directory into ``<output_dir>/summary``.

    * ``envelope_<group>.png`` for every group whose cases vary a numeric input: power
      required, collective, longitudinal cyclic and pitch attitude (or the largest eigenvalue
      real part when modes were computed) against airspeed (or the first varied input), one
      line per combination of the other grid inputs (e.g. per weight); Monte Carlo groups
      plot the sample mean.  The power panel shows the power available.
    * ``modes_<group>.png``: rigid-body eigenvalues, coloured by the same x input.
    * ``statistics.csv`` / ``statistics.json``: for groups with ``[random]``, per grid point and
      numeric output, n, mean, std, standard error and the ``confidence`` interval of the mean
      over the successful samples; ``montecarlo_<group>.png`` histograms of the main outputs.
    """
    import matplotlib

    matplotlib.use("Agg")
    out = Path(output_dir)
    st = _study_of(out)
    table = load_results(out)
    sdir = out / "summary"
    sdir.mkdir(exist_ok=True)
    files, stats, lines = [], [], []
    n_ok = sum(table.column("success").to_pylist()) if table.num_rows else 0
    lines.append(f"study {st.name!r}: {table.num_rows}/{st.n_cases} cases with results, {n_ok} successful, "
                 f"{table.num_rows - n_ok} failed")
    catalogue = {c[0]: c for c in _catalogue(st.spec)}
    input_cols = {c[0] for c in _input_catalogue(st.spec)}
    for g in st.spec["groups"]:
        idx = [i for i, gr in enumerate(table.column("group").to_pylist()) if gr == g["name"]]
        if not idx:
            continue
        sub = table.take(idx)
        f = _envelope_plot(sub, g, sdir, catalogue)
        files += f
        if g["random"] and g["random"]["n"] >= 2:
            s, fig = _montecarlo(sub, g, sdir, catalogue, input_cols, confidence)
            stats += s
            if fig:
                files.append(fig)
    if stats:
        import csv

        keys = ["group", "grid_index", "point", "output", "unit", "n", "mean", "std", "sem", "ci_low", "ci_high",
                "confidence"]
        with open(sdir / "statistics.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=keys)
            w.writeheader()
            for s in stats:
                w.writerow({k: s[k] for k in keys})
        _write_json(sdir / "statistics.json", stats)
        files += [str(sdir / "statistics.csv"), str(sdir / "statistics.json")]
        lines.append(f"Monte Carlo statistics ({confidence:.0%} confidence interval of the mean, Student t):")
        # the reductions of the simulated signals are what a Monte Carlo is usually about
        shown = [s for s in stats if re.match(r"^sim_.+_(min|max|mean|std|final)$", s["output"])] or stats
        for s in shown[:16]:
            lines.append(f"  {s['group']:<14} {s['point']:<26} {s['output']:<24} n={s['n']:<4d} "
                         f"mean {s['mean']:11.5g}  std {s['std']:10.4g}  CI [{s['ci_low']:.5g}, {s['ci_high']:.5g}]"
                         f" {s['unit']}")
        if len(shown) > 16:
            lines.append(f"  ... {len(stats)} rows in all in {sdir / 'statistics.csv'}")
    text = "\n".join(lines)
    (sdir / "summary.txt").write_text(text + "\n")
    files.append(str(sdir / "summary.txt"))
    return Summary(str(out), files, stats, text)


def _varied(sub, names):
    out = []
    for n in names:
        vals = [v for v in sub.column(n).to_pylist() if v is not None]
        if len(set(vals)) > 1:
            out.append(n)
    return out


def _input_column(var):
    return CONDITIONS[var].column if var in CONDITIONS else var


def _envelope_plot(sub, g, sdir, catalogue):
    import matplotlib.pyplot as plt

    grid_cols = [_input_column(v) for v in g["grid"]]
    numeric = [c for c in grid_cols if catalogue[c][1] in ("f8", "i8")]
    varied = _varied(sub, numeric)
    if not varied:
        return []
    x = "airspeed_kt" if "airspeed_kt" in varied else varied[0]
    series = [c for c in grid_cols if c != x and c in _varied(sub, grid_cols)]
    ys = [c for c in ("power_hp", "col_pct", "lon_pct", "theta_deg") if c in sub.column_names]
    if "modes_max_real" in sub.column_names:
        ys = ys[:3] + ["modes_max_real"]
    present = [c for c in ys if any(v is not None for v in sub.column(c).to_pylist())]
    if not present:
        return []
    data = _columns_np(sub, [x] + series + present + ["success", "trim_success"])
    ok = [bool(a) for a in data["trim_success"]]
    keys = sorted({tuple(data[s][i] for s in series) for i in range(sub.num_rows)},
                  key=lambda k: tuple((v is None, v) for v in k))
    nrow = 2 if len(present) > 2 else 1
    ncol = 2 if len(present) > 1 else 1
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 3.8 * nrow), squeeze=False)
    for ax, y in zip(axes.flat, present):
        for key in keys:
            pts = {}
            for i in range(sub.num_rows):
                if tuple(data[s][i] for s in series) != key or not ok[i] or data[y][i] is None:
                    continue
                pts.setdefault(data[x][i], []).append(data[y][i])
            if not pts:
                continue
            xs = sorted(pts)
            label = ", ".join(f"{s} = {v:g}" if isinstance(v, float) else f"{s} = {v}" for s, v in zip(series, key))
            ax.plot(xs, [float(np.mean(pts[v])) for v in xs], ".-", label=label or None)
        fails = [data[x][i] for i in range(sub.num_rows) if not ok[i]]
        if y == "power_hp":
            ax.axhline(g["power_available_hp"], color="k", ls="--", lw=0.8, label="power available")
        if y == "modes_max_real":
            ax.axhline(0.0, color="k", lw=0.8)
        unit = catalogue[y][2]
        ax.set_ylabel(f"{y} ({unit})" if unit else y)
        ax.set_xlabel(f"{x} ({catalogue[x][2]})" if catalogue[x][2] else x)
        if fails:
            ax.plot(fails, [ax.get_ylim()[0]] * len(fails), "rx", ms=6, label="no trim")
        ax.grid(alpha=0.3)
        if keys and any(keys) or fails or y == "power_hp":
            ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(present):]:
        ax.set_visible(False)
    fig.suptitle(f"{g['name']}: trim envelope" + (f" — {g['description']}" if g["description"] else ""), fontsize=10)
    fig.tight_layout()
    path = sdir / f"envelope_{g['name']}.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    files = [str(path)]
    if "mode_real" in sub.column_names:
        files += _modes_plot(sub, g, sdir, x, catalogue)
    return files


def _modes_plot(sub, g, sdir, x, catalogue):
    import matplotlib.pyplot as plt

    names, re_, im, xv = (sub.column(c).to_pylist() for c in ("mode_name", "mode_real", "mode_imag", x))
    pts = [(r, i, xx) for ns, rs, is_, xx in zip(names, re_, im, xv) if ns
           for n, r, i in zip(ns, rs, is_) if "flapping" not in n and "rotor" not in n and "SCAS" not in n]
    if not pts:
        return []
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    sc = ax.scatter([p[0] for p in pts], [p[1] for p in pts], c=[p[2] for p in pts], cmap="viridis", s=14)
    fig.colorbar(sc, ax=ax, label=f"{x} ({catalogue[x][2]})" if catalogue[x][2] else x)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("real part (1/s)")
    ax.set_ylabel("imaginary part (rad/s)")
    ax.set_title(f"{g['name']}: rigid-body eigenvalues", fontsize=10)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = sdir / f"modes_{g['name']}.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return [str(path)]


def _montecarlo(sub, g, sdir, catalogue, input_cols, confidence):
    import matplotlib.pyplot as plt

    skip = set(BOOKKEEPING_COLUMNS) | {c[0] for c in _BOOK_FIRST} | input_cols
    outs = [n for n in sub.column_names if n not in skip and catalogue.get(n, (0, ""))[1] in ("f8", "i8")]
    grid_cols = [_input_column(v) for v in g["grid"]]
    data = _columns_np(sub, outs + grid_cols + ["grid_index", "success"])
    stats = []
    for gi in sorted(set(data["grid_index"])):
        rows = [i for i in range(sub.num_rows) if data["grid_index"][i] == gi and data["success"][i]]
        first = next(i for i in range(sub.num_rows) if data["grid_index"][i] == gi)
        point = ", ".join(f"{c}={data[c][first]:g}" if isinstance(data[c][first], float) else f"{c}={data[c][first]}"
                          for c in grid_cols) or "all"
        for o in outs:
            vals = [data[o][i] for i in rows if data[o][i] is not None]
            if not vals:
                continue
            s = mean_confidence_interval(vals, confidence)
            stats.append({"group": g["name"], "grid_index": gi, "point": point, "output": o,
                          "unit": catalogue[o][2], **s})
    main = [o for o in outs if o.startswith("sim_") and (o.endswith("_max") or o.endswith("_min") or o.endswith("_std"))]
    main = (main or [o for o in outs if o in ("power_hp", "col_pct", "theta_deg")])[:6]
    if not main:
        return stats, None
    ncol = min(3, len(main))
    nrow = math.ceil(len(main) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.3 * ncol, 3.3 * nrow), squeeze=False)
    for ax, o in zip(axes.flat, main):
        for gi in sorted(set(data["grid_index"])):
            vals = [data[o][i] for i in range(sub.num_rows)
                    if data["grid_index"][i] == gi and data["success"][i] and data[o][i] is not None]
            if not vals:
                continue
            s = mean_confidence_interval(vals, confidence)
            line = ax.axvline(s["mean"], lw=1.2)
            ax.hist(vals, bins=min(20, max(3, len(vals) // 2)), alpha=0.45, color=line.get_color())
            if math.isfinite(s["ci_low"]):
                ax.axvspan(s["ci_low"], s["ci_high"], color=line.get_color(), alpha=0.15)
        ax.set_xlabel(o, fontsize=8)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(main):]:
        ax.set_visible(False)
    fig.suptitle(f"{g['name']}: Monte Carlo, {g['random']['n']} samples per point (line: mean, band: "
                 f"{confidence:.0%} CI of the mean)", fontsize=9)
    fig.tight_layout()
    path = sdir / f"montecarlo_{g['name']}.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return stats, str(path)


# ----------------------------------------------------------------------------- command line
def _parser():
    ap = argparse.ArgumentParser(prog="helidyn study", description="Large studies: grids and Monte Carlo of trims, "
                                 "linear models and simulations, run with Dask, results in Parquet.",
                                 epilog="examples:\n  helidyn study run example --output out/study/example\n"
                                 "  helidyn study run my_study.toml --workers 2\n"
                                 "  helidyn study run my_study.toml --scheduler tcp://127.0.0.1:8786\n"
                                 "  helidyn study resume out/study/example\n  helidyn study summary out/study/example",
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="action", required=True, metavar="ACTION")

    def where(p):
        p.add_argument("--scheduler", metavar="ADDR", help="Dask scheduler address (tcp://host:port), 'local' for a "
                       "LocalCluster or 'inprocess' (default: chosen from the amount of work)")
        p.add_argument("--workers", type=int, metavar="N", help="LocalCluster worker processes (default: one per "
                       "core; 0: in-process)")
        p.add_argument("--batch-size", dest="batch_size", type=int, metavar="N", help="cases per Dask task")
        p.add_argument("--max-cases", dest="max_cases", type=int, metavar="N",
                       help="compute at most N missing cases, then stop (resume later)")
        p.add_argument("--quiet", action="store_true", help="print nothing but errors")

    p = sub.add_parser("run", help="run a study file (or the built-in 'example')")
    p.add_argument("file", metavar="FILE")
    p.add_argument("--output", metavar="DIR", help="output directory (default out/study/<name>)")
    p.add_argument("--overwrite", action="store_true", help="replace another study in DIR")
    where(p)
    p = sub.add_parser("resume", help="continue an interrupted study: compute only the missing cases")
    p.add_argument("dir", metavar="DIR")
    p.add_argument("--retry-failed", dest="retry_failed", action="store_true", help="compute failed cases again")
    where(p)
    p = sub.add_parser("summary", help="plots and Monte Carlo statistics of a study directory")
    p.add_argument("dir", metavar="DIR")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    return ap


def _print_run(run: StudyRun):
    print(run.describe())
    for cid, stage, msg in run.failures[:8]:
        print(f"  failed {cid} ({stage}): {msg}")
    if run.results_path:
        print(f"results: {run.results_path}")
    if run.summary is not None:
        print(run.summary.text)
        print("summary files: " + ", ".join(run.summary.files))


def main(argv=None) -> int:
    """``helidyn study run FILE | resume DIR | summary DIR``; returns the exit code.

    Errors are one line on stderr with exit code 2; an interrupted run exits with 130.
    ``argv`` may start with ``"study"`` (the whole ``helidyn`` command line) or not.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["study"]:
        argv = argv[1:]
    args = _parser().parse_args(argv)
    out_dir = None
    try:
        if args.action == "summary":
            s = summarize(args.dir)
            if not args.quiet:
                print(s.text)
                print("summary files: " + ", ".join(s.files))
            return 0
        kw = dict(scheduler=args.scheduler, workers=args.workers, batch_size=args.batch_size,
                  max_cases=args.max_cases, progress=not args.quiet)
        if args.action == "run":
            st = load_study(args.file)
            out_dir = args.output or str(Path("out") / "study" / st.name)
            if not args.quiet:
                print(f"study {st.name!r}: {st.n_cases} cases in {len(st.spec['groups'])} group"
                      f"{'s' if len(st.spec['groups']) != 1 else ''}; output {out_dir}")
            run = run_study(st, out_dir, overwrite=args.overwrite, **kw)
        else:
            out_dir = args.dir
            run = resume_study(args.dir, retry_failed=args.retry_failed, **kw)
        if not args.quiet:
            _print_run(run)
        return 0
    except KeyboardInterrupt:
        print("helidyn: interrupted; finished cases are saved"
              + (f"; resume with: helidyn study resume {out_dir}" if out_dir else ""), file=sys.stderr)
        return 130
    except (StudyError, ValueError, ImportError, OSError) as exc:
        print(f"helidyn: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
