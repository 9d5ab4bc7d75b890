"""Whole-process benchmarks, side by side with JSBSim: what a user waits for at the shell.

Each row starts a fresh process (interpreter start, imports, cache loads, the work, the files,
exit) and times it from outside; memory rows poll the child's resident high-water mark
(``VmHWM``).  Called by bench/run.py (section "whole processes"); see bench/README.md.
"""

from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

SIM_SECONDS = 2000.0
#: the turbulence rows fly 300 s: an unpiloted helicopter does not survive 2000 s of moderate turbulence
#: (the flight envelope stops the bare AH-1G at the ground after 75 s from 500 ft; with the example
#: SCAS it flies 381 s), and a row must time a run that completes
TURB_SECONDS = 300.0
JSB_SCRIPT = textwrap.dedent(
    """
    import sys, jsbsim
    jsbsim.FGJSBBase().debug_lvl = 0
    fdm = jsbsim.FGFDMExec(None)
    fdm.load_model("ah1s")
    fdm["ic/vc-kts"] = 60.0
    fdm["ic/h-agl-ft"] = 1000.0
    fdm.run_ic()
    if sys.argv[2] == "turbulence":
        fdm["atmosphere/turb-type"] = 3  # MIL-F-8785C Dryden (JSBSim's 'Milspec')
        fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = 30.0 * 1.6878098571
        fdm["atmosphere/turbulence/milspec/severity"] = 4  # moderate
    n = int(round(float(sys.argv[1]) / fdm.get_delta_t()))
    run = fdm.run
    for _ in range(n):
        run()
    """
)
JSB_TRIM = (
    "import jsbsim; jsbsim.FGJSBBase().debug_lvl = 0; f = jsbsim.FGFDMExec(None); f.load_model('ah1s'); f.run_ic()"
)


def _hwm_mb(pid):
    """The child's resident high-water mark since its exec (VmHWM), MB; None once it is gone.

    Not ``ru_maxrss``: Linux carries a forked child's high-water mark over its exec, so a child of
    this (large) benchmark process would report this process's memory."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def _timed(cmd, cwd, env=None):
    """(wall seconds, exit code, peak resident MB, stderr) of one process."""
    import threading

    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    peak = [0.0]

    def watch():
        while p.poll() is None:
            m = _hwm_mb(p.pid)
            if m is not None:
                peak[0] = max(peak[0], m)
            time.sleep(0.02)

    w = threading.Thread(target=watch, daemon=True)
    w.start()
    err = p.stderr.read()
    p.wait()
    w.join()
    p.stderr.close()
    return time.perf_counter() - t0, p.returncode, peak[0], err.strip()


def _repeat(cmd, cwd, n, env=None):
    out = [_timed(cmd, cwd, env) for _ in range(n)]
    return [o[0] for o in out], out


def bench_processes(rows, details, reps, Row, rate_row, time_row, section):
    section("whole processes, side by side with JSBSim")
    exe = Path(sys.executable).with_name("helidyn")
    helidyn = [str(exe)] if exe.exists() else [sys.executable, "-m", "helidyn.cli"]
    try:
        import jsbsim  # noqa: F401

        have_jsb = True
    except ImportError:
        have_jsb = False
        print("  JSBSim rows skipped: jsbsim not installed")
    n = max(reps["cli"], 3)
    work = Path(tempfile.mkdtemp(prefix="helidyn-bench-"))
    info = {}
    try:
        # warm the cache and the file system once (untimed)
        _timed(helidyn + ["simulate", "--speed", "60kt", "--duration", "1s", "--quiet"], work)

        from helidyn import _jit

        aot = _jit.aot_path()
        core = (
            "the ahead-of-time core"
            if aot and os.path.exists(aot) and os.environ.get("HELIDYN_AOT", "") != "0"
            else "the JIT (no ahead-of-time core built)"
        )

        def sim_rows(key, extra_args, jsb_mode, target, floor, seconds=SIM_SECONDS):
            cmd = helidyn + ["simulate", "--speed", "60kt", "--duration", f"{seconds:g}s", "--quiet"] + extra_args
            times, runs = _repeat(cmd, work, n)
            if core.startswith("the ahead"):  # the same command on the JIT, as before the module existed
                jit_times, _ = _repeat(cmd, work, n, dict(os.environ, HELIDYN_AOT="0"))
            codes = {r[1] for r in runs}
            completed = codes == {0}  # a run that ended early (ground, envelope) times the wrong thing
            csv = work / "out" / "simulate" / "simulation.csv"
            size = csv.stat().st_size / 1e6 if csv.exists() else 0.0
            h = rate_row(
                f"proc_{key}_helidyn",
                "`" + " ".join([f"helidyn simulate --speed 60kt --duration {seconds:g}s --quiet"] + extra_args) + "`",
                times,
                seconds,
                "sim s / wall s",
                note=f"whole process, exit {sorted(codes)}"
                + ("" if completed else " (NOT completed: the run ended early, the row is invalid)")
                + f"; CSV {size:.0f} MB (every step, all columns); on {core}",
            )
            rows.append(h)
            if core.startswith("the ahead"):
                rows.append(
                    rate_row(
                        f"proc_{key}_helidyn_jit",
                        "  (reference) the same with HELIDYN_AOT=0: on the JIT (numba's import and cache load)",
                        jit_times,
                        seconds,
                        "sim s / wall s",
                    )
                )
            info[key] = {"helidyn_seconds": times, "csv_mb": size}
            if not have_jsb:
                return
            jt, jruns = _repeat([sys.executable, "-c", JSB_SCRIPT, f"{seconds:g}", jsb_mode], work, n)
            j = rate_row(
                f"proc_{key}_jsbsim",
                f"  JSBSim ah1s {seconds:g} s"
                + (" with Milspec Dryden turbulence" if jsb_mode != "plain" else "")
                + ", whole process",
                jt,
                seconds,
                "sim s / wall s",
                note=f"python -c: load_model('ah1s'), run_ic(), fdm.run() loop; exit {sorted({r[1] for r in jruns})}",
            )
            rows.append(j)
            med, best = h.median / j.median, h.best / j.best
            rows.append(
                Row(
                    f"proc_{key}_ratio",
                    "  ratio helidyn / JSBSim (real-time factors)",
                    "x",
                    med,
                    best,
                    n,
                    target,
                    completed and med >= floor,
                )
            )
            info[key]["jsbsim_seconds"] = jt

        sim_rows("simulate", [], "plain", ">= 3", 3.0)
        sim_rows(
            "simulate_turbulence",
            ["--turbulence", "moderate", "--seed", "1", "--scas", "ah1g_example"],
            "turbulence",
            ">= 2",
            2.0,
            TURB_SECONDS,
        )

        # trim, whole process, against JSBSim's load_model + run_ic
        ht, hruns = _repeat(helidyn + ["trim", "--speed", "60kt"], work, n)
        rows.append(
            time_row(
                "proc_trim_helidyn",
                "`helidyn trim --speed 60kt`, whole process",
                ht,
                unit="s",
                scale=1.0,
                note=f"exit {sorted({r[1] for r in hruns})}",
            )
        )
        if have_jsb:
            jt, _ = _repeat([sys.executable, "-c", JSB_TRIM], work, n)
            rows.append(
                time_row(
                    "proc_trim_jsbsim", "  JSBSim load_model('ah1s'); run_ic(), whole process", jt, unit="s", scale=1.0
                )
            )
            med, best = statistics.median(ht) / statistics.median(jt), min(ht) / min(jt)
            rows.append(
                Row(
                    "proc_trim_ratio",
                    "  ratio helidyn trim / JSBSim start (times; lower is better)",
                    "x",
                    med,
                    best,
                    n,
                    "<= 4",
                    med <= 4.0,
                )
            )

        # first commands after an install: an empty compile cache
        cold_dir = work / "cold-cache"
        env = dict(os.environ, HELIDYN_CACHE_DIR=str(cold_dir))
        t, rc, _, err = _timed(helidyn + ["trim", "--speed", "60kt"], work, env)
        compiled = any(cold_dir.rglob("*.nbi"))
        announced = "compiling" in err
        rows.append(
            time_row(
                "proc_trim_cold",
                "first `helidyn trim` with an empty compile cache",
                [t],
                unit="s",
                scale=1.0,
                target="<= 15 s; a compile announced",
                limit=15.0,
                note=f"exit {rc}; "
                + (
                    ("compiled, " + ("announced" if announced else "NOT announced")) if compiled else "nothing compiled"
                ),
            )
        )
        rows[-1].met = rows[-1].met and (announced or not compiled)
        info["cold_trim_stderr"] = err[-500:]
        t, rc, _, err = _timed(helidyn + ["simulate", "--speed", "60kt", "--duration", "1s", "--quiet"], work, env)
        announced = "compiling" in err
        rows.append(
            time_row(
                "proc_simulate_cold",
                "  first `helidyn simulate` with that cache (compiles the model)",
                [t],
                unit="s",
                scale=1.0,
                target="announced",
                note=f"exit {rc}; {'announced on stderr' if announced else 'NOT announced'}",
            )
        )
        rows[-1].met = announced
        info["cold_simulate_stderr"] = err[-500:]

        # memory: a 10-hour run streamed to disk against a 10-second run
        mem = {}
        for label, seconds in (("10 s", 10.0), ("10 h", 36000.0)):
            cmd = helidyn + [
                "simulate",
                "--speed",
                "60kt",
                "--duration",
                f"{seconds:g}s",
                "--quiet",
                "--output-rate",
                "10Hz",
                "--output",
                str(work / f"mem-{seconds:g}"),
            ]
            t, rc, rss, _ = _timed(cmd, work)
            mem[label] = (t, rc, rss)
            shutil.rmtree(work / f"mem-{seconds:g}", ignore_errors=True)
        grow = mem["10 h"][2] - mem["10 s"][2]
        rows.append(
            Row(
                "proc_memory_10h",
                "peak memory, 10 h run streamed to disk (10 Hz rows) minus a 10 s run",
                "MB",
                grow,
                grow,
                1,
                "<= 200",
                grow <= 200.0,
                note=f"peak RSS {mem['10 s'][2]:.0f} MB and {mem['10 h'][2]:.0f} MB; the 10 h run took "
                f"{mem['10 h'][0]:.0f} s (exit {mem['10 h'][1]})",
            )
        )
        info["memory"] = mem
    finally:
        shutil.rmtree(work, ignore_errors=True)
    details["processes"] = info
