"""Output catalogue: every result column (name, type, unit, description) and the Arrow schema.

A catalogue entry is ``(name, type, unit, description)`` with type one of ``f8``, ``i8``,
``bool``, ``str``, ``list<f8>``, ``list<str>``; :func:`_schema` turns the catalogue of a study
into the pyarrow schema of its result rows (units in each field's metadata).
"""

from __future__ import annotations

import fnmatch

from helidyn.config.schema import lookup
from helidyn.study.variables import CONDITIONS

FORMAT = "helidyn-study/1"  # of normalised studies, their result schemas and manifests

# columns that change between two runs of the same study (when and how fast it ran)
BOOKKEEPING_COLUMNS = ("session", "t_case_s", "t_trim_s", "t_linearize_s", "t_simulate_s")
METRIC_STATS = ("min", "max", "mean", "std", "final")


def _trim_columns():
    c = [("trim_success", "bool", "", "trim found a flyable equilibrium")]
    for k in ("lon", "col", "lat", "ped"):
        c.append((f"{k}_in", "f8", "in", f"{k} control position (internal convention)"))
    for k in ("lon", "col", "lat", "ped"):
        c.append((f"{k}_pct", "f8", "%", f"{k} control, percent of travel"))
    for k in ("theta0", "A1s", "B1s", "theta0_tr"):
        c.append((f"{k}_deg", "f8", "deg", f"blade angle {k}"))
    c += [
        ("theta_deg", "f8", "deg", "pitch attitude"),
        ("phi_deg", "f8", "deg", "roll attitude"),
        ("trim_sideslip_deg", "f8", "deg", "track angle from heading (solved or given)"),
        ("trim_turn_rate_deg_s", "f8", "deg/s", "turn rate (solved or given)"),
    ]
    for k in ("a0", "a1s", "b1s", "a1", "b1"):
        c.append((f"{k}_deg", "f8", "deg", f"flapping {k}"))
    c += [
        ("mu", "f8", "", "advance ratio"),
        ("power_hp", "f8", "hp", "power required"),
        ("power_mr_hp", "f8", "hp", "main-rotor power"),
        ("power_tr_hp", "f8", "hp", "tail-rotor power"),
        ("torque_mr_ftlb", "f8", "ft lb", "main-rotor torque"),
        ("torque_tr_ftlb", "f8", "ft lb", "tail-rotor torque"),
        ("thrust_lb", "f8", "lb", "main-rotor thrust"),
        ("tr_thrust_lb", "f8", "lb", "tail-rotor thrust"),
        ("max_residual", "f8", "", "largest trim residual / its tolerance"),
        ("nfev", "i8", "", "model evaluations of the trim"),
    ]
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
    c = [
        ("lin_model", "str", "", "6dof (App. I) or full"),
        ("lin_states", "list<str>", "", "state names"),
        ("lin_A", "list<f8>", "", "state matrix F, row-major, SI-free internal units"),
        ("lin_B", "list<f8>", "", "control matrix G, row-major (per inch)"),
    ]
    for n in _derivative_names():
        c.append((f"deriv_{n}", "f8", _derivative_unit(n), f"stability/control derivative {n}"))
    return c


def _modes_columns():
    return [
        ("mode_name", "list<str>", "", "mode names (helidyn.analysis.modes)"),
        ("mode_real", "list<f8>", "1/s", "eigenvalue real parts"),
        ("mode_imag", "list<f8>", "rad/s", "eigenvalue imaginary parts (>= 0)"),
        ("mode_wn", "list<f8>", "rad/s", "natural frequencies"),
        ("mode_zeta", "list<f8>", "", "damping ratios"),
        ("modes_max_real", "f8", "1/s", "largest eigenvalue real part (> 0: unstable)"),
        ("modes_stable", "bool", "", "every eigenvalue has a negative real part"),
    ]


def _simulate_columns(metrics):
    c = [
        ("sim_success", "bool", "", "simulation completed"),
        ("sim_outcome", "str", "", "completed, ground impact, envelope exceeded or diverged"),
        ("sim_message", "str", "", "simulation message"),
        ("sim_t_end_s", "f8", "s", "last simulated time"),
        ("sim_clipped_samples", "i8", "", "samples with a control clipped to its travel"),
    ]
    for m in metrics:
        for s in METRIC_STATS:
            c.append((f"sim_{m}_{s}", "f8", "", f"{s} of {m} over the run"))
    return c


def _history_columns():
    """Columns of a simulation's time history (for checking metric and history names)."""
    from helidyn.sim.history import columns

    return tuple(columns())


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


def _pa_type(t):
    import pyarrow as pa

    return {
        "f8": pa.float64(),
        "i8": pa.int64(),
        "bool": pa.bool_(),
        "str": pa.string(),
        "list<f8>": pa.list_(pa.float64()),
        "list<str>": pa.list_(pa.string()),
    }[t]


def _input_catalogue(spec):
    cols = []
    for name, c in CONDITIONS.items():
        cols.append((c.column, "str" if c.column == "lateral" else "f8", c.unit, f"flight condition {name}"))
    for var, canon in spec["aircraft_columns"].items():
        section, prm = lookup(canon)
        t = {"str": "str", "int": "i8"}.get(prm.kind, "f8")
        cols.append((var, t, prm.unit, f"aircraft parameter {canon} ({prm.name})"))
    cols += [
        ("input", "str", "", "named pilot input"),
        ("turbulence", "str", "", "Dryden severity"),
        ("turbulence_seed", "i8", "", "turbulence seed"),
    ]
    return cols


_BOOK_FIRST = [
    ("case", "i8", "", "case number in study order"),
    ("case_id", "str", "", "group-index"),
    ("group", "str", "", "group name"),
    ("index", "i8", "", "case number within the group"),
    ("grid_index", "i8", "", "grid point within the group"),
    ("sample", "i8", "", "random sample (null without [random])"),
    ("success", "bool", "", "every stage succeeded"),
    ("stage", "str", "", "stage that failed (null on success)"),
    ("message", "str", "", "ok, or the first failure"),
]
_BOOK_LAST = [
    ("session", "i8", "", "run session that computed the case (0 = first run)"),
    ("t_case_s", "f8", "s", "wall time of the case"),
    ("t_trim_s", "f8", "s", "wall time of the trim"),
    ("t_linearize_s", "f8", "s", "wall time of linearization and modes"),
    ("t_simulate_s", "f8", "s", "wall time of the simulation"),
]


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


def _input_column(var):
    return CONDITIONS[var].column if var in CONDITIONS else var
