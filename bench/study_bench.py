#!/usr/bin/env python3
"""Study throughput: cases per second in-process (serial) vs a Dask LocalCluster.

A benchmark, not a test: nothing here fails.  Run with ``.venv/bin/python bench/study_bench.py``
(needs ``pip install -e ".[study]"``); prints a table and writes ``out/bench/study_results.json``.

Three workloads of independent cases on the built-in AH-1G, each run through
:func:`helidyn.study.run_study` end to end (case expansion, computation, Parquet part files,
manifest; no summary plots):

* ``trim``: trims only (a few ms a case): Dask's per-task overhead matters most here;
* ``trim+modes``: trim, App. I linear model, modes;
* ``trim+sim``: trim and an 8 s RK4 simulation (dt 0.01 s) with a doublet in moderate turbulence.

For each: ``serial`` is ``scheduler="inprocess"``; ``cluster`` is a LocalCluster of N worker
processes (one thread each) on 127.0.0.1, timed after start-up and a warm-up run (so workers
have loaded the numba cache).  The cluster's start-up is timed separately and added for the
``cluster incl. start`` rate, which is what a single study run from the command line sees.
``raw compute`` is the bare :func:`helidyn.study.compute_case` loop in this process, without
any writing, to show what storage costs.  ``machine ceiling`` runs that loop in N processes at
once with plain multiprocessing: the best any scheduler can do on this machine.  Every rate is the
median of ``--repeat`` runs; the cluster results are checked to equal the serial ones (bookkeeping columns aside).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
try:
    import helidyn  # noqa: F401
except ImportError:  # pragma: no cover - plain checkout without the editable install
    sys.path.insert(0, str(REPO / "src"))

from helidyn import study as S  # noqa: E402
from helidyn.study.executors import _cpu_count  # noqa: E402


def workloads(scale):
    """(name, study dict) per workload; ``scale`` multiplies the case counts."""
    n_air = max(2, int(20 * scale))
    trim = {
        "study": {"name": "bench-trim"},
        "group": [
            {
                "name": "g",
                "compute": ["trim"],
                "grid": {
                    "weight": [7000, 7500, 8000, 8500, 9000, 9500],
                    "altitude": [0, 2000, 4000],
                    "airspeed": {"start": 0, "stop": 140, "num": n_air},
                },
            }
        ],
    }
    modes = {
        "study": {"name": "bench-modes"},
        "group": [
            {
                "name": "g",
                "compute": ["trim", "modes"],
                "grid": {"weight": [7000, 8000, 9000, 9500], "airspeed": {"start": 0, "stop": 140, "num": n_air}},
                "fixed": {"altitude": 1000},
            }
        ],
    }
    sim = {
        "study": {"name": "bench-sim", "seed": 1},
        "inputs": {"d": {"lon": {"kind": "doublet", "start": 1.0, "amplitude": 0.5, "width": 1.0}}},
        "group": [
            {
                "name": "g",
                "compute": ["trim", "simulate"],
                "fixed": {"airspeed": 80, "altitude": 500, "input": "d", "turbulence": "moderate"},
                "random": {
                    "n": max(4, int(40 * scale)),
                    "cg_station": {"distribution": "uniform", "low": 192, "high": 200},
                },
                "simulate": {"duration": 8.0, "dt": 0.01, "metrics": ["nz", "q", "theta_deg"]},
            }
        ],
    }
    return [("trim", trim), ("trim+modes", modes), ("trim+sim", sim)]


def _raw_loop(spec):
    """Seconds for the bare compute_case loop over a study's cases (in a fresh process)."""
    st = S.load_study(spec)
    cases = [c.to_dict() for c in st.cases()]
    S.compute_case(st.spec, cases[0])
    t0 = time.perf_counter()
    for c in cases:
        S.compute_case(st.spec, c)
    return time.perf_counter() - t0


def parallel_ceiling(spec, n):
    """Throughput of n processes computing at once vs one alone (plain multiprocessing, no Dask).

    What the machine itself allows: on a VM the vCPUs may share a physical core or memory
    bandwidth, so n processes need not give n times the work of one."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    with ctx.Pool(1) as pool:
        one = pool.map(_raw_loop, [spec])[0]
    with ctx.Pool(n) as pool:
        many = pool.map(_raw_loop, [spec] * n)
    return {"one_process_s": one, "concurrent_s": many, "throughput_ratio": n * one / max(many)}


def timed_run(spec, out, **kw):
    t0 = time.perf_counter()
    run = S.run_study(spec, out, progress=False, summary=False, overwrite=True, **kw)
    dt = time.perf_counter() - t0
    assert run.complete, run.describe()
    return dt, run


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=_cpu_count(), help="LocalCluster worker processes")
    ap.add_argument("--repeat", type=int, default=3, help="timed repetitions per row (median reported)")
    ap.add_argument("--scale", type=float, default=1.0, help="multiply the number of cases")
    ap.add_argument("--out", default=str(REPO / "out" / "bench" / "study_results.json"))
    args = ap.parse_args(argv)

    from distributed import Client, LocalCluster

    t_bench = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix="helidyn-study-bench-"))
    loads = workloads(args.scale)
    # compile or load the model core here first, so worker start-up only loads the cache
    t0 = time.perf_counter()
    for _name, spec in loads:
        st = S.load_study(spec)
        S.compute_case(st.spec, st.cases()[0].to_dict())
    warm_s = time.perf_counter() - t0

    t0 = time.perf_counter()
    cluster = LocalCluster(
        n_workers=args.workers,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )
    client = Client(cluster)
    start_s = time.perf_counter() - t0
    # first task on each worker: imports and numba cache load (what a fresh cluster pays once)
    t0 = time.perf_counter()
    spec0 = S.load_study(loads[-1][1])
    client.run(S.compute_case, spec0.spec, spec0.cases()[0].to_dict())
    worker_warm_s = time.perf_counter() - t0

    ceiling = parallel_ceiling(loads[-1][1], args.workers)
    rows = []
    try:
        for name, spec in loads:
            st = S.load_study(spec)
            n = st.n_cases
            cases = [c.to_dict() for c in st.cases()]
            raw = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                for c in cases:
                    S.compute_case(st.spec, c)
                raw.append(time.perf_counter() - t0)
            ser, clu = [], []
            timed_run(spec, tmp / f"{name}-warm", scheduler=client)  # warm-up, untimed
            for _r in range(args.repeat):
                dt, _ = timed_run(spec, tmp / f"{name}-serial", scheduler="inprocess")
                ser.append(dt)
                dt, run = timed_run(spec, tmp / f"{name}-cluster", scheduler=client)
                clu.append(dt)
            same = S.load_results(tmp / f"{name}-serial", bookkeeping=False).equals(
                S.load_results(tmp / f"{name}-cluster", bookkeeping=False)
            )
            m_raw, m_ser, m_clu = (statistics.median(v) for v in (raw, ser, clu))
            rows.append(
                {
                    "workload": name,
                    "cases": n,
                    "batch_size": run.batch_size,
                    "raw_compute_cases_per_s": n / m_raw,
                    "serial_cases_per_s": n / m_ser,
                    "cluster_cases_per_s": n / m_clu,
                    "cluster_incl_start_cases_per_s": n / (m_clu + start_s + worker_warm_s),
                    "speedup": m_ser / m_clu,
                    "ms_per_case_serial": 1e3 * m_ser / n,
                    "identical_results": bool(same),
                    "serial_s": ser,
                    "cluster_s": clu,
                    "raw_s": raw,
                }
            )
    finally:
        client.close()
        cluster.close()

    w = args.workers
    print(
        f"helidyn study throughput: {os.cpu_count()} cores, LocalCluster of {w} worker processes "
        f"(1 thread each); median of {args.repeat}"
    )
    print(
        f"  LocalCluster start {start_s:.2f} s, first task on the workers (imports, numba cache) "
        f"{worker_warm_s:.2f} s; warm-up in this process {warm_s:.2f} s"
    )
    hdr = (
        f"  {'workload':<11} {'cases':>6} {'batch':>6} {'raw':>9} {'serial':>9} {'cluster':>9} "
        f"{'+start':>9} {'speedup':>8} {'ms/case':>8} {'same':>5}"
    )
    print(hdr)
    print("  " + "-" * (len(hdr) - 2))
    for r in rows:
        print(
            f"  {r['workload']:<11} {r['cases']:>6d} {r['batch_size']:>6d} {r['raw_compute_cases_per_s']:>9.1f} "
            f"{r['serial_cases_per_s']:>9.1f} {r['cluster_cases_per_s']:>9.1f} "
            f"{r['cluster_incl_start_cases_per_s']:>9.1f} {r['speedup']:>7.2f}x {r['ms_per_case_serial']:>8.2f} "
            f"{'yes' if r['identical_results'] else 'NO':>5}"
        )
    print(
        "  (cases/s; raw = compute_case loop without storage; +start = cluster incl. its start-up and worker warm-up)"
    )
    print(
        f"  machine ceiling: {w} processes computing trim+sim at once (plain multiprocessing, no Dask) give "
        f"{ceiling['throughput_ratio']:.2f}x the throughput of one"
    )
    import dask
    import distributed
    import numpy
    import pyarrow

    res = {
        "meta": {
            "machine": platform.platform(),
            "cores": os.cpu_count(),
            "python": platform.python_version(),
            "numpy": numpy.__version__,
            "dask": dask.__version__,
            "distributed": distributed.__version__,
            "pyarrow": pyarrow.__version__,
            "workers": w,
            "repeat": args.repeat,
            "scale": args.scale,
            "cluster_start_s": start_s,
            "worker_warm_s": worker_warm_s,
            "local_warm_s": warm_s,
            "total_s": time.perf_counter() - t_bench,
            "parallel_ceiling": ceiling,
        },
        "results": rows,
    }
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1))
    print(f"written: {out}")
    import shutil

    shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
