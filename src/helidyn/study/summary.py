"""The summary of a study directory: plots, Monte Carlo statistics and a text, in ``summary/``."""

from __future__ import annotations

import csv
import os
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

from helidyn.study.catalogue import _catalogue, _input_catalogue
from helidyn.study.plots import _envelope_plot, _montecarlo_plot
from helidyn.study.stats import _montecarlo_statistics
from helidyn.study.store import _study_of, _write_json, load_results


@dataclass
class Summary:
    """What :func:`summarize` wrote: plot and table paths, the Monte Carlo statistics and a text."""

    output_dir: str
    files: list
    statistics: list  # dicts: group, grid_index, point, output, n, mean, std, sem, ci_low, ci_high
    text: str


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

    The files are written into ``summary.partial/``, which then replaces ``summary/`` whole: a run
    stopped meanwhile (Ctrl-C, SIGTERM) leaves the previous complete summary or none, never a
    half-written one.
    """
    out = Path(output_dir)
    st = _study_of(out)
    table = load_results(out)
    final = out / "summary"
    sdir = out / PARTIAL
    shutil.rmtree(sdir, ignore_errors=True)  # left by a run stopped while it summarised
    sdir.mkdir()
    try:
        files, stats, text = _write_summary(out, st, table, sdir, final, confidence)
        old = out / (PARTIAL + ".old")
        shutil.rmtree(old, ignore_errors=True)
        if final.exists():
            os.replace(final, old)
        os.replace(sdir, final)
        shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(sdir, ignore_errors=True)
    files = [str(final / Path(f).name) for f in files]
    return Summary(str(out), files, stats, text)


#: the directory a summary is written into before it replaces ``summary/``
PARTIAL = "summary.partial"


def _write_summary(out, st, table, sdir, final, confidence):
    """Write the summary files into ``sdir`` (the text names ``final``, where they will be); ``(files,
    statistics, text)``."""
    files, stats, lines = [], [], []
    n_ok = sum(table.column("success").to_pylist()) if table.num_rows else 0
    lines.append(
        f"study {st.name!r}: {table.num_rows}/{st.n_cases} cases with results, {n_ok} successful, "
        f"{table.num_rows - n_ok} failed"
    )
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
            s, outs, data = _montecarlo_statistics(sub, g, catalogue, input_cols, confidence)
            fig = _montecarlo_plot(sub, g, sdir, outs, data, confidence)
            stats += s
            if fig:
                files.append(fig)
    if stats:
        keys = [
            "group",
            "grid_index",
            "point",
            "output",
            "unit",
            "n",
            "mean",
            "std",
            "sem",
            "ci_low",
            "ci_high",
            "confidence",
        ]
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
            lines.append(
                f"  {s['group']:<14} {s['point']:<26} {s['output']:<24} n={s['n']:<4d} "
                f"mean {s['mean']:11.5g}  std {s['std']:10.4g}  CI [{s['ci_low']:.5g}, {s['ci_high']:.5g}]"
                f" {s['unit']}"
            )
        if len(shown) > 16:
            lines.append(f"  ... {len(stats)} rows in all in {final / 'statistics.csv'}")
    text = "\n".join(lines)
    (sdir / "summary.txt").write_text(text + "\n")
    files.append(str(sdir / "summary.txt"))
    return files, stats, text
