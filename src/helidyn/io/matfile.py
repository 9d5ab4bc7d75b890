"""Linear models to MATLAB ``.mat`` files (scipy.io)."""

from __future__ import annotations

import numpy as np


def save_linear_model(lm, path) -> str:
    """Write a :class:`~helidyn.analysis.linearize.LinearModel` with the conventional names F, G (and
    A, B), the state and control names and units, the trim point and the model kind; returns ``path``."""
    from scipy.io import savemat

    savemat(
        path,
        {
            "F": lm.A,
            "G": lm.B,
            "A": lm.A,
            "B": lm.B,
            "states": np.array(lm.states, dtype=object),
            "controls": np.array(lm.controls, dtype=object),
            "state_units": np.array(lm.state_units, dtype=object),
            "x0": lm.x0,
            "u0": lm.u0,
            "kind": lm.kind,
        },
    )
    return str(path)
