"""Numbers of a study's results: confidence intervals and the Monte Carlo statistics per grid point."""

from __future__ import annotations

import math

import numpy as np

from helidyn.study.catalogue import _BOOK_FIRST, BOOKKEEPING_COLUMNS, _input_column


def mean_confidence_interval(values, confidence: float = 0.95) -> dict:
    """Mean, standard deviation (ddof 1), standard error and the Student-t confidence
    interval of the mean of ``values`` (NaNs ignored).  Keys: n, mean, std, sem, ci_low,
    ci_high, confidence.  With fewer than two values std, sem and the interval are NaN."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    n = int(x.size)
    mean = float(np.mean(x)) if n else math.nan
    if n < 2:
        return {
            "n": n,
            "mean": mean,
            "std": math.nan,
            "sem": math.nan,
            "ci_low": math.nan,
            "ci_high": math.nan,
            "confidence": confidence,
        }
    from scipy.stats import t as student_t

    std = float(np.std(x, ddof=1))
    sem = std / math.sqrt(n)
    h = float(student_t.ppf(0.5 + confidence / 2.0, n - 1)) * sem
    return {
        "n": n,
        "mean": mean,
        "std": std,
        "sem": sem,
        "ci_low": mean - h,
        "ci_high": mean + h,
        "confidence": confidence,
    }


def _columns_np(table, names):
    return {n: table.column(n).to_pylist() for n in names if n in table.column_names}


def _varied(sub, names):
    out = []
    for n in names:
        vals = [v for v in sub.column(n).to_pylist() if v is not None]
        if len(set(vals)) > 1:
            out.append(n)
    return out


def _montecarlo_statistics(sub, g, catalogue, input_cols, confidence):
    """Statistics of a Monte Carlo group per grid point and numeric output (successful samples);
    returns them with the outputs and the columns (as lists) that :func:`_montecarlo_plot` draws."""
    skip = set(BOOKKEEPING_COLUMNS) | {c[0] for c in _BOOK_FIRST} | input_cols
    outs = [n for n in sub.column_names if n not in skip and catalogue.get(n, (0, ""))[1] in ("f8", "i8")]
    grid_cols = [_input_column(v) for v in g["grid"]]
    data = _columns_np(sub, outs + grid_cols + ["grid_index", "success"])
    stats = []
    for gi in sorted(set(data["grid_index"])):
        rows = [i for i in range(sub.num_rows) if data["grid_index"][i] == gi and data["success"][i]]
        first = next(i for i in range(sub.num_rows) if data["grid_index"][i] == gi)
        point = (
            ", ".join(
                f"{c}={data[c][first]:g}" if isinstance(data[c][first], float) else f"{c}={data[c][first]}"
                for c in grid_cols
            )
            or "all"
        )
        for o in outs:
            vals = [data[o][i] for i in rows if data[o][i] is not None]
            if not vals:
                continue
            s = mean_confidence_interval(vals, confidence)
            stats.append(
                {"group": g["name"], "grid_index": gi, "point": point, "output": o, "unit": catalogue[o][2], **s}
            )
    return stats, outs, data
