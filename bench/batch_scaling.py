"""Batch scaling: vehicle-steps per second against the number of vehicles N and the run length, and the
memory a batch takes per vehicle against what its arrays need.

Called by bench/run.py (section "batch scaling"); see bench/README.md.  Every vehicle starts from the
100 kt trim with fixed controls; ``batch_simulate(..., outputs=False)`` (states only, all cores).
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import textwrap
import time

MEMORY_SCRIPT = textwrap.dedent(
    """
    import os, sys, numpy as np
    from helidyn import load_helicopter
    from helidyn.analysis.trim import trim
    from helidyn.integrate.batch import batch_simulate

    def rss():
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")

    n_veh, steps = int(sys.argv[1]), int(sys.argv[2])
    heli = load_helicopter()
    r = trim(heli, airspeed=100 * 1.6878098571, altitude=1000.0)
    def run(n):
        ctl = np.broadcast_to(r.u, (n, steps + 1, r.u.size))
        return batch_simulate(heli.prm, np.broadcast_to(r.x, (n, r.x.size)), ctl, 0.01, outputs=False)
    run(1)  # compiled code loaded, allocator warm
    before = rss()
    xs, _, done, codes = run(n_veh)
    assert done.min() == steps and not codes.any()  # every vehicle flew its steps inside the envelope
    print(rss() - before)
    """
)


def _resident_growth(args):
    """Bytes of resident memory a batch of ``args`` = (N, steps) adds to a process, with its result alive."""
    p = subprocess.run([sys.executable, "-c", MEMORY_SCRIPT, *map(str, args)], capture_output=True, text=True)
    try:
        return int(p.stdout.strip().splitlines()[-1]), p.returncode, p.stderr.strip()[-300:]
    except (ValueError, IndexError):
        return float("nan"), p.returncode, p.stderr.strip()[-300:]


def bench_batch_scaling(rows, details, reps, tr100, Row, rate_row, section, quick=False):
    import numpy as np

    from helidyn.integrate.batch import batch_simulate
    from helidyn.model.indices import NP, NU, NX

    section("batch scaling (states only, all cores)")
    heli = tr100.helicopter
    info = {"n": {}, "steps": {}, "memory": {}}

    def rate(n_veh, steps, repeat):
        ctl = np.broadcast_to(tr100.u, (n_veh, steps + 1, tr100.u.size))
        x0 = np.broadcast_to(tr100.x, (n_veh, NX))
        out = np.empty((n_veh, steps + 1, NX))
        batch_simulate(heli.prm, x0, ctl, 0.01, outputs=False, out=out)  # warm: compiled code, first touch
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            batch_simulate(heli.prm, x0, ctl, 0.01, outputs=False, out=out)
            times.append(time.perf_counter() - t0)
        return times

    sizes = (1, 10, 100, 1000, 10_000) if quick else (1, 10, 100, 1000, 10_000, 100_000)
    steps = 50
    for n_veh in sizes:
        times = rate(n_veh, steps, 2 if n_veh >= 10_000 else (3 if quick else 5))
        row = rate_row(
            f"batch_scale_n{n_veh}",
            f"batch N = {n_veh:,}, {steps} steps",
            times,
            n_veh * steps,
            "vehicle-steps/s",
            target=">= 1,000,000" if n_veh == 1000 else "",
            floor=1e6 if n_veh == 1000 else None,
            note=f"{statistics.median(times) * 1e3:.1f} ms per batch",
        )
        rows.append(row)
        info["n"][n_veh] = times
    for length in (10, 100, 1000):
        times = rate(1000, length, 3 if quick else 5)
        rows.append(
            rate_row(
                f"batch_scale_len{length}",
                f"batch N = 1,000, {length} steps",
                times,
                1000 * length,
                "vehicle-steps/s",
                note=f"{statistics.median(times) * 1e3:.1f} ms per batch",
            )
        )
        info["steps"][length] = times

    # memory per vehicle: resident memory a batch adds with its result alive, against the arrays it
    # returns (the states and the completed-step count); the contiguous parameter vectors, controls and
    # initial states it makes while it runs are freed when it returns
    steps_m = 100
    arrays = (steps_m + 1) * NX * 8 + 8
    for n_veh in (10_000, 50_000):
        grow, code, err = _resident_growth((n_veh, steps_m))
        per = grow / n_veh
        rows.append(
            Row(
                f"batch_memory_n{n_veh}",
                f"memory per vehicle, N = {n_veh:,}, {steps_m} steps (resident growth / N)",
                "kB",
                per / 1024,
                per / 1024,
                1,
                f"<= 1.1 x {arrays / 1024:.1f} kB (the arrays)",
                per <= 1.1 * arrays,
                note=f"{grow / 2**20:.0f} MB for {n_veh:,} vehicles; the returned states need {arrays / 1024:.1f} kB "
                f"per vehicle; while running it also holds parameters {NP * 8 / 1024:.1f} kB and controls "
                f"{(steps_m + 1) * NU * 8 / 1024:.1f} kB per vehicle; exit {code} {err}",
            )
        )
        info["memory"][n_veh] = {"resident_growth_bytes": grow, "array_bytes_per_vehicle": arrays}
    details["batch_scaling"] = info
