"""Time histories of simulation runs: the columns, their units, and the :class:`TimeHistory` container.

A row holds the time, every model state, the controls (and gusts), derived outputs in labelled units
(airspeed kt, angles deg, altitude ft, power hp, torque ft lb, rotor rpm) and the per-component
forces and moments.  :func:`block` turns the compiled loop's state and output arrays into rows.
"""

from __future__ import annotations

import math

import numpy as np

from helidyn import _display
from helidyn.model.indices import (
    CONTROL_NAMES,
    CONTROL_UNITS,
    D_TOTAL,
    GUST_NAMES,
    GUST_UNITS,
    NU,
    NU_GUST,
    OUTPUT_NAMES,
    STATE_NAMES,
    STATE_UNITS,
    X_A1S,
    X_B1S,
    X_OMEGA,
    X_Q0,
    X_ZD,
)
from helidyn.units import DEG_PER_RAD, KT_PER_FPS

OUTPUTS = (
    "airspeed_kt",
    "alpha_deg",
    "beta_deg",
    "nz",
    "phi_deg",
    "theta_deg",
    "psi_deg",
    "altitude_ft",
    "power_hp",
    "power_mr_hp",
    "torque_mr_ftlb",
    "thrust_lb",
    "tr_thrust_lb",
    "rotor_rpm",
    "a1_deg",
    "b1_deg",
    "a1s_deg",
    "b1s_deg",
    "theta0_deg",
    "A1s_deg",
    "B1s_deg",
    "theta0_tr_deg",
    "inflow_lambda",
    "mu",
    "vrs_flag",
)
COMPONENT_COLUMNS = tuple(OUTPUT_NAMES[: D_TOTAL + 6])
#: the unit of each derived output (the name ends with it where it is not plain)
OUTPUT_UNITS = {
    "airspeed_kt": "kt",
    "alpha_deg": "deg",
    "beta_deg": "deg",
    "nz": "g",
    "phi_deg": "deg",
    "theta_deg": "deg",
    "psi_deg": "deg",
    "altitude_ft": "ft",
    "power_hp": "hp",
    "power_mr_hp": "hp",
    "torque_mr_ftlb": "ft lb",
    "thrust_lb": "lb",
    "tr_thrust_lb": "lb",
    "rotor_rpm": "rpm",
    "a1_deg": "deg",
    "b1_deg": "deg",
    "a1s_deg": "deg",
    "b1s_deg": "deg",
    "theta0_deg": "deg",
    "A1s_deg": "deg",
    "B1s_deg": "deg",
    "theta0_tr_deg": "deg",
    "inflow_lambda": "-",
    "mu": "-",
    "vrs_flag": "-",
}


def column_units() -> dict[str, str]:
    """The unit of every history column: ``{column: unit}`` (``"-"`` for a pure number)."""
    units = {"t": "s"}
    units.update(zip(STATE_NAMES, STATE_UNITS, strict=True))
    units.update((f"u_{n}", u) for n, u in zip(CONTROL_NAMES, CONTROL_UNITS, strict=True))
    units.update(zip(GUST_NAMES, GUST_UNITS, strict=True))
    units.update(OUTPUT_UNITS)
    units.update((f"d_{n}", "in") for n in ("lon", "col", "lat", "ped"))
    units.update((n, "lb" if n[-1] in "XYZ" else "lb ft") for n in COMPONENT_COLUMNS)
    return units


#: the columns shown in a history's HTML view (those it has)
_SHOWN = ("airspeed_kt", "altitude_ft", "theta_deg", "phi_deg", "psi_deg", "power_hp", "rotor_rpm", "nz")


class TimeHistory:
    """A simulated time history.  ``data`` is a NumPy structured array with one field per column.

    A long run streamed to a file and not kept in memory (:func:`helidyn.sim.run.simulate`'s
    ``in_memory``) reads its file the first time ``data`` is asked for; ``in_memory`` says which.
    ``output_path`` is the file the rows went to (``csv_path`` when it is a CSV), ``json_path`` the
    metadata beside it.
    """

    def __init__(
        self,
        data,
        success: bool,
        message: str,
        meta: dict | None = None,
        csv_path: str | None = None,
        json_path: str | None = None,
        *,
        loader=None,
        output_path: str | None = None,
        outcome: str | None = None,
    ):
        self._data = data
        self._loader = loader
        self.success = success
        #: completed, ground impact, envelope exceeded, diverged or interrupted
        #: (:data:`helidyn.integrate.envelope.OUTCOMES`)
        self.outcome = outcome if outcome is not None else ("completed" if success else "diverged")
        self.message = message
        self.meta = {} if meta is None else meta
        self.csv_path = csv_path
        self.json_path = json_path
        self.output_path = output_path if output_path is not None else csv_path

    @property
    def in_memory(self) -> bool:
        return self._data is not None

    @property
    def data(self):
        if self._data is None:
            if self._loader is None:
                raise ValueError("this history holds no rows and has no file to read them from")
            self._data = self._loader()
        return self._data

    @property
    def t(self):
        return self.data["t"]

    def __getitem__(self, name):
        if name not in self.columns:
            raise KeyError(f"no column {name!r} in this history (it has {len(self.columns)}: see .columns)")
        return self.data[name]

    def __len__(self):
        return len(self.data)

    @property
    def columns(self):
        return self.data.dtype.names

    def states(self):
        """(n, NX) array of the model states."""
        missing = [n for n in STATE_NAMES if n not in self.columns]
        if missing:
            raise ValueError(f"this history was written without the state columns ({', '.join(missing[:3])}, ...)")
        return np.column_stack([self.data[n] for n in STATE_NAMES])

    @property
    def units(self) -> dict[str, str]:
        """The unit of each column of this history, ``{column: unit}``."""
        every = column_units()
        return {n: every.get(n, "-") for n in self.columns}

    def to_dataframe(self, columns=None):
        """The history as a pandas DataFrame indexed by time (index ``"t"``, s), one column per value;
        ``df.attrs["units"]`` maps each column (and ``"t"``) to its unit.

        ``columns``: None or ``"all"`` for every column, else column names and groups as a list or a
        comma-separated string (:data:`helidyn.sim.output.COLUMN_GROUPS`): ``"outputs"`` for the
        derived outputs in labelled units (``airspeed_kt``, ``theta_deg``, ...), ``"states"`` for the
        model states (internal units), ``"controls"``, ``"gusts"``, ``"commands"``, ``"components"``.
        Needs pandas (``pip install 'helidyn[pandas]'``)."""
        pd = _display.need_pandas("TimeHistory.to_dataframe")
        names = self._selected(columns)
        d = self.data
        index = pd.Index(np.asarray(d["t"]), name="t")
        df = pd.DataFrame({n: np.asarray(d[n]) for n in names}, index=index, columns=list(names))
        units = self.units
        df.attrs["units"] = {"t": "s", **{n: units[n] for n in names}}
        return df

    def _selected(self, columns):
        """The columns of a selection that this history has (a named column it lacks: ValueError)."""
        if columns is None or columns == "all":
            return [n for n in self.columns if n != "t"]
        from helidyn.sim.output import COLUMN_GROUPS, select_columns

        chosen = select_columns(columns)
        items = [s.strip() for s in columns.split(",")] if isinstance(columns, str) else list(columns)
        missing = [n for n in items if n not in COLUMN_GROUPS and n not in self.columns]
        if missing:
            raise ValueError(f"columns: this history has no column {missing[0]!r} (it was run with a column selection)")
        have = set(self.columns)
        return [n for n in chosen if n != "t" and n in have]

    def to_csv(self, path):
        """Write the history to CSV (every value exactly: it reads back to the same double); returns ``path``."""
        from helidyn.io.tables import BlockCsvWriter

        w = BlockCsvWriter(path, self.columns)
        try:
            d = self.data
            w.write_block(np.column_stack([d[n] for n in self.columns]) if len(d) else np.zeros((0, len(self.columns))))
        finally:
            w.close()
        return str(path)

    def _span(self) -> str:
        if self._data is None:
            return f"rows in {self.output_path}"
        n = len(self._data)
        if not n:
            return "no rows"
        t = self._data["t"]
        return f"{n} rows, t {t[0]:g} to {t[-1]:g} s, {len(self._data.dtype.names)} columns"

    def __repr__(self) -> str:
        start = (self.meta.get("trim") or {}).get("condition")
        aircraft = self.meta.get("aircraft")
        frm = f"; {aircraft or ''} from {start}" if start else (f"; {aircraft}" if aircraft else "")
        dt = self.meta.get("dt_s")
        step = f" (dt {dt:g} s)" if isinstance(dt, float) else ""
        text = f"<TimeHistory {self.outcome}: {self._span()}{step}{frm}"
        if self.outcome != "completed":
            text += f"; {self.message}"
        return _display.clip(text, _display.REPR_LIMIT - 1) + ">"

    def _repr_html_(self) -> str:
        rows: list[tuple[str, object]] = [("outcome", f"{self.outcome}: {self.message}"), ("rows", self._span())]
        for key, label in (("aircraft", "aircraft"), ("dt_s", "step (s)"), ("loop", "loop")):
            if self.meta.get(key) is not None:
                rows.append((label, self.meta[key]))
        start = (self.meta.get("trim") or {}).get("condition")
        if start:
            rows.append(("start", start))
        if self.output_path:
            rows.append(("file", self.output_path))
        table = _display.facts_table("TimeHistory", rows)
        if self._data is None or not len(self._data):
            return table
        shown = [c for c in _SHOWN if c in self.columns]
        if not shown:
            return table
        units = self.units
        d = self._data
        values = [[f"{c} ({units[c]})", d[c][0], d[c][-1], float(np.min(d[c])), float(np.max(d[c]))] for c in shown]
        grid = _display.grid_table(
            f"outputs (all {len(self.columns)} columns: .columns, .to_dataframe())",
            ["", f"t = {d['t'][0]:g} s", f"t = {d['t'][-1]:g} s", "min", "max"],
            values,
        )
        return f"<div>{table}{grid}</div>"


def columns():
    return (
        ("t",)
        + STATE_NAMES
        + tuple(f"u_{n}" for n in CONTROL_NAMES)
        + GUST_NAMES
        + OUTPUTS
        + ("d_lon", "d_col", "d_lat", "d_ped")
        + COMPONENT_COLUMNS
    )


_DIAG_INDEX = {n: i for i, n in enumerate(OUTPUT_NAMES)}


def block(ts, xs, us, dgs):
    """Rows of the history columns for many samples at once (states, controls with gusts, model outputs)."""
    q0, q1, q2, q3 = (xs[:, X_Q0 + i] for i in range(4))
    nrm = np.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    q0, q1, q2, q3 = q0 / nrm, q1 / nrm, q2 / nrm, q3 / nrm
    theta = np.arcsin(np.clip(2.0 * (q0 * q2 - q1 * q3), -1.0, 1.0))
    phi = np.arctan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2))
    psi = np.arctan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3))

    def d(name):
        return dgs[:, _DIAG_INDEX[name]]

    gust = us[:, NU:NU_GUST] if us.shape[1] >= NU_GUST else np.zeros((len(ts), 6))
    cols = [
        ts[:, None],
        xs,
        us[:, :NU],
        gust,
        np.column_stack(
            [
                d("vair") * KT_PER_FPS,
                d("alpha") * DEG_PER_RAD,
                d("beta") * DEG_PER_RAD,
                d("nz"),
                phi * DEG_PER_RAD,
                theta * DEG_PER_RAD,
                psi * DEG_PER_RAD,
                -xs[:, X_ZD],
                d("p_req"),
                d("p_mr"),
                d("q"),
                d("t"),
                d("tr_t"),
                xs[:, X_OMEGA] * 60 / (2 * math.pi),
                d("a1w") * DEG_PER_RAD,
                d("b1w") * DEG_PER_RAD,
                xs[:, X_A1S] * DEG_PER_RAD,
                xs[:, X_B1S] * DEG_PER_RAD,
                d("theta0") * DEG_PER_RAD,
                d("a1s") * DEG_PER_RAD,
                d("b1s") * DEG_PER_RAD,
                d("theta0_tr") * DEG_PER_RAD,
                d("lam"),
                d("mu"),
                d("flag"),
                d("d_lon"),
                d("d_col"),
                d("d_lat"),
                d("d_ped"),
            ]
        ),
        np.column_stack([d(n) for n in COMPONENT_COLUMNS]),
    ]
    return np.column_stack(cols)
