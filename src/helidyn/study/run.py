"""Running a study: :func:`run_study`, :func:`resume_study` and the driver loop that streams
finished cases into part files and the manifest."""

from __future__ import annotations

import json
import math
import signal
import socket
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from helidyn.study.catalogue import FORMAT
from helidyn.study.errors import StudyError
from helidyn.study.executors import _batch_size, _check_where, _choose_executor, _Dask, _InProcess
from helidyn.study.progress import ProgressInfo, ProgressPrinter
from helidyn.study.spec import Study, load_study
from helidyn.study.store import (
    _atomic_write_bytes,
    _check_sources,
    _clear,
    _completed,
    _Lock,
    _need_pyarrow,
    _part_files,
    _study_of,
    _write_history,
    _write_json,
    _write_parquet,
    load_results,
)
from helidyn.study.summary import Summary, summarize


@dataclass
class StudyRun:
    """Outcome of :func:`run_study` / :func:`resume_study`."""

    output_dir: str
    name: str
    n_cases: int
    n_done_before: int  # rows already on disk when this session started
    n_computed: int  # cases computed by this session
    n_done: int  # cases with a result now
    n_failed: int  # of those, unsuccessful
    seconds: float
    rate: float  # cases/s of this session
    executor: str  # "in-process", "LocalCluster (2 workers)", "scheduler tcp://..."
    batch_size: int
    complete: bool
    results_path: str | None = None
    summary: Summary | None = None
    failures: list = field(default_factory=list)  # (case_id, stage, message), first few

    @property
    def n_missing(self):
        return self.n_cases - self.n_done

    def results(self, bookkeeping=True):
        return load_results(self.output_dir, bookkeeping=bookkeeping)

    def describe(self):
        s = (
            f"study {self.name!r}: {self.n_done}/{self.n_cases} cases done, {self.n_failed} failed; this session "
            f"computed {self.n_computed} in {self.seconds:.1f} s ({self.rate:.1f} cases/s, {self.executor})"
        )
        if not self.complete:
            s += f"; {self.n_missing} missing: resume with 'helidyn study resume {self.output_dir}'"
        return s


def run_study(
    study: str | Path | Mapping | Study,
    output_dir: str | Path | None = None,
    *,
    scheduler=None,
    workers: int | None = None,
    progress: bool | Callable | None = True,
    batch_size: int | None = None,
    max_cases: int | None = None,
    overwrite: bool = False,
    flush_every: int | None = None,
    flush_seconds: float = 2.0,
    summary: bool = True,
) -> StudyRun:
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
    then raised.  While ``results.parquet`` or the summary is written, they raise it too, leaving the
    previous file (or none), never a half-written one.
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
            return _execute(
                old,
                out,
                scheduler,
                workers,
                progress,
                batch_size,
                max_cases,
                False,
                flush_every,
                flush_seconds,
                summary,
            )
        if not overwrite:
            raise StudyError(
                str(out),
                "output",
                str(out),
                "holds another study" + (f" ({old.name!r})" if old else "") + "; choose another directory or overwrite",
            )
        _clear(out)
    elif _part_files(out):
        if not overwrite:
            raise StudyError(
                str(out),
                "output",
                str(out),
                "holds study results without study.json; choose another directory or overwrite",
            )
        _clear(out)
    _write_json(sj, {"spec": st.spec, "source": st.source, "text": st.text, "hash": st.hash})
    if st.text is not None:
        _atomic_write_bytes(out / "study.toml", st.text.encode())
    _write_json(
        out / "manifest.json",
        {
            "format": FORMAT,
            "study": st.name,
            "study_hash": st.hash,
            "n_cases": st.n_cases,
            "created": _now(),
            "sessions": [],
            "parts": [],
            "complete": False,
        },
    )
    return _execute(
        st, out, scheduler, workers, progress, batch_size, max_cases, False, flush_every, flush_seconds, summary
    )


def resume_study(
    output_dir: str | Path,
    *,
    scheduler=None,
    workers: int | None = None,
    progress: bool | Callable | None = True,
    batch_size: int | None = None,
    max_cases: int | None = None,
    retry_failed: bool = False,
    flush_every: int | None = None,
    flush_seconds: float = 2.0,
    summary: bool = True,
) -> StudyRun:
    """Continue the study in ``output_dir``: compute only the cases without a result on disk.

    Cases lost with a worker (stage ``"worker"``) count as missing; with ``retry_failed``
    every unsuccessful case is computed again.  Other arguments as :func:`run_study`.
    """
    _need_pyarrow()
    out = Path(output_dir)
    st = _study_of(out)
    _check_sources(st, str(out / "study.json"))
    return _execute(
        st, out, scheduler, workers, progress, batch_size, max_cases, retry_failed, flush_every, flush_seconds, summary
    )


def _now():
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


class _SigTerm:
    """SIGTERM -> KeyboardInterrupt in the driver, so a terminated run writes what it finished (and
    the command line reports it as an interruption, exit code 130)."""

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


def _execute(
    st: Study,
    out: Path,
    scheduler,
    workers,
    progress,
    batch_size,
    max_cases,
    retry_failed,
    flush_every,
    flush_seconds,
    want_summary,
) -> StudyRun:
    import pyarrow as pa

    if max_cases is not None and (not isinstance(max_cases, int) or isinstance(max_cases, bool) or max_cases < 0):
        raise StudyError("", "max_cases", max_cases, "an integer >= 0")
    _check_where(scheduler, workers)
    show = ProgressPrinter() if progress is True else (progress if callable(progress) else None)
    schema = st.schema()
    cases = st.cases()
    with _Lock(out):
        for tmp in (
            list(out.glob("*.tmp")) + list((out / "results").glob("*.tmp")) + list((out / "histories").glob("*.tmp"))
        ):
            tmp.unlink(missing_ok=True)  # left by a killed run; never complete files
        done = _completed(out)
        redo = {cid for cid, (ok, stage) in done.items() if stage == "worker" or (retry_failed and not ok)}
        todo = [c for c in cases if c.case_id not in done or c.case_id in redo]
        n_done_before = len(done) - len(redo & set(done))
        if max_cases is not None:
            todo = todo[:max_cases]
        manifest_path = out / "manifest.json"
        manifest = (
            json.loads(manifest_path.read_text())
            if manifest_path.is_file()
            else {
                "format": FORMAT,
                "study": st.name,
                "study_hash": st.hash,
                "n_cases": st.n_cases,
                "created": _now(),
                "sessions": [],
                "parts": [],
                "complete": False,
            }
        )
        session = len(manifest["sessions"])
        t0 = time.perf_counter()
        executor = _InProcess() if not todo else _choose_executor(st, todo, scheduler, workers)
        start_s = time.perf_counter() - t0
        nw = executor.n_workers if isinstance(executor, _Dask) else 1
        bsize = _batch_size(st, todo, nw, batch_size)
        flush_n = flush_every if flush_every is not None else max(bsize, 20)
        sess = {
            "session": session,
            "started": _now(),
            "executor": executor.description,
            "executor_start_s": round(start_s, 3),
            "batch_size": bsize,
            "to_compute": len(todo),
            "computed": 0,
            "status": "running",
            "host": socket.gethostname(),
        }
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
            return ProgressInfo(
                n_done,
                n_failed,
                st.n_cases,
                computed,
                rem,
                el,
                rate,
                rem / rate if rate > 0 else (0.0 if rem == 0 else math.inf),
            )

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

        batches = [[c.to_dict() for c in todo[i : i + bsize]] for i in range(0, len(todo), bsize)]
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
            sess.update(
                {
                    "status": status,
                    "computed": computed,
                    "ended": _now(),
                    "seconds": round(time.perf_counter() - t_start, 3),
                }
            )
            manifest["complete"] = n_done >= st.n_cases
            _write_json(manifest_path, manifest)
            if show and todo:
                show(info(), final=True) if isinstance(show, ProgressPrinter) else show(info())
        seconds = time.perf_counter() - t_start
        results_path = None
        if n_done >= st.n_cases:
            results_path = out / "results.parquet"
            with _SigTerm():  # written atomically; SIGTERM meanwhile: interrupted (resume writes it)
                _write_parquet(results_path, load_results(out))
    run = StudyRun(
        str(out),
        st.name,
        st.n_cases,
        n_done_before,
        computed,
        n_done,
        n_failed,
        seconds,
        computed / seconds if seconds > 0 else 0.0,
        executor.description,
        bsize,
        n_done >= st.n_cases,
        str(results_path) if results_path else None,
        None,
        failures,
    )
    if want_summary and run.complete:
        with _SigTerm():  # SIGTERM while summarising: interrupted, and no half-written summary/
            run.summary = summarize(out)
    return run
