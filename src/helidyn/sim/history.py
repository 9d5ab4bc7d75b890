"""Time histories of simulation runs: the columns, their units, and the :class:`TimeHistory` container.

A row holds the time, every model state, the controls (and gusts), derived outputs in labelled units
(airspeed kt, angles deg, altitude ft, power hp, torque ft lb, rotor rpm) and the per-component
forces and moments.  :func:`block` turns the compiled loop's state and output arrays into rows.
"""

from __future__ import annotations

import math

import numpy as np

from helidyn.model.indices import (
    CONTROL_NAMES,
    D_TOTAL,
    GUST_NAMES,
    NU,
    NU_GUST,
    OUTPUT_NAMES,
    STATE_NAMES,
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

    def to_dataframe(self):
        """A pandas DataFrame (pandas is optional)."""
        import pandas as pd

        return pd.DataFrame({n: self.data[n] for n in self.columns})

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

    def __repr__(self):
        state = f"{len(self._data)} rows" if self._data is not None else f"rows in {self.output_path}"
        return f"<TimeHistory: {self.message}; {state}>"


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
