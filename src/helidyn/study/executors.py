"""Where cases run: in this process or on a Dask cluster, how many cases make a task."""

from __future__ import annotations

import logging
import math
import os
import queue
import threading
import time

from helidyn.study.compute import compute_case, run_batch
from helidyn.study.cost import _estimate, _group_index
from helidyn.study.errors import StudyError
from helidyn.study.spec import Study
from helidyn.study.variables import CONDITIONS, SIM_VARIABLES

# Starting a LocalCluster and loading the model in its workers takes ~2.5 s here, and two
# worker processes give only ~1.2x the throughput of one on this 2-vCPU machine (measured with
# plain multiprocessing too), so a cluster pays off only from ~15 s of work; on machines with
# more real cores the break-even comes sooner, and --workers / scheduler= force a cluster.
_INPROCESS_BELOW_S = 15.0
_TASK_TARGET_S = 0.25  # aim for tasks at least this long: Dask's per-task overhead is ~ms


def _cpu_count():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class _Executor:
    """Runs batches of cases and yields ``(batch, results)`` as they finish."""

    description = ""

    def run(self, spec, batches):
        raise NotImplementedError

    def close(self):
        pass


class _InProcess(_Executor):
    """Cases one after another in this process, on one daemon thread.

    Not on the main thread on purpose: helidyn.sim.run.simulate takes over SIGINT/SIGTERM while
    it runs in the main thread (to end its own run early), so a stop request would reach the
    simulation instead of the study driver.  Off the main thread simulate leaves the signals
    alone; the driver, waiting here, gets them at once and stops after writing what finished.
    The case running at that moment is abandoned (a daemon thread does not hold up the exit) and
    computed again on resume.
    """

    description = "in-process"

    def run(self, spec, batches):
        cases = [c for b in batches for c in b]
        results: queue.Queue = queue.Queue(maxsize=64)
        stop = threading.Event()

        def work():
            for c in cases:
                if stop.is_set():
                    return
                try:
                    item = (c, compute_case(spec, c), None)
                except BaseException as exc:  # _Interrupted or a bug outside a case's own try
                    item = (c, None, exc)
                while not stop.is_set():
                    try:
                        results.put(item, timeout=0.2)
                        break
                    except queue.Full:
                        continue
                if item[2] is not None:
                    return

        th = threading.Thread(target=work, name="helidyn-study-inprocess", daemon=True)
        th.start()
        try:
            for _ in cases:
                while True:
                    try:
                        c, res, exc = results.get(timeout=0.2)
                        break
                    except queue.Empty:
                        if not th.is_alive() and results.empty():
                            raise RuntimeError("the in-process worker thread ended early") from None
                if exc is not None:
                    raise exc
                yield [c], [res]  # one case at a time: finer progress and flushing
        finally:
            stop.set()


class _Dask(_Executor):
    def __init__(self, scheduler, workers):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ImportError(
                "running a study on a Dask cluster needs dask.distributed: "
                "pip install 'helidyn[study]' (or scheduler='inprocess')"
            ) from None

        self.cluster = None
        self.own_client = True
        self.n = None
        if scheduler is not None and hasattr(scheduler, "submit") and hasattr(scheduler, "gather"):
            self.client, self.own_client = scheduler, False
            self.description = f"scheduler {getattr(getattr(scheduler, 'scheduler', None), 'address', '?')}"
        elif scheduler is not None and hasattr(scheduler, "scheduler_address"):
            self.client = Client(scheduler)
            self.description = f"cluster {scheduler.scheduler_address}"
        elif isinstance(scheduler, str) and scheduler != "local":
            try:
                self.client = Client(scheduler, timeout=10)
            except (OSError, TimeoutError, ValueError) as exc:
                raise StudyError("", "scheduler", scheduler, f"cannot connect to the Dask scheduler: {exc}") from None
            self.description = f"scheduler {scheduler}"
        else:
            n = workers or _cpu_count()
            # processes, one thread each: the model core holds the GIL, so threads would not run in parallel
            self.cluster = LocalCluster(
                n_workers=n,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
            self.client = Client(self.cluster)
            self.n = n
            self.description = f"LocalCluster ({n} worker{'s' if n != 1 else ''})"
        self.futures = []

    @property
    def n_workers(self):
        if self.n is not None:
            return self.n
        try:
            return max(1, len(self.client.scheduler_info(n_workers=-1)["workers"]))
        except TypeError:  # pragma: no cover - older distributed without n_workers
            return max(1, len(self.client.scheduler_info()["workers"]))
        except Exception:  # pragma: no cover
            return 1

    def run(self, spec, batches):
        from distributed import as_completed

        token = f"{spec['name']}-{os.getpid()}-{time.time_ns()}"
        fut_batch = {}
        # the spec goes to the workers once, not pickled into every task (in a list: scatter
        # would spread a bare dict's values)
        spec_f = self.client.scatter([spec], broadcast=True, hash=False)[0]
        self.futures.append(spec_f)
        for i, b in enumerate(batches):
            f = self.client.submit(run_batch, spec_f, b, key=f"helidyn-study-{token}-{i}", pure=False, retries=0)
            fut_batch[f.key] = b
            self.futures.append(f)
        for f in as_completed([f for f in self.futures if f.key in fut_batch]):
            b = fut_batch[f.key]
            try:
                res = f.result()
            except Exception as exc:  # the task (not a case) failed: worker lost, cancelled, ...
                msg = f"{type(exc).__name__}: {str(exc).strip().splitlines()[0] if str(exc).strip() else ''}"
                res = [(_failure_row(spec, c, "worker", msg), None) for c in b]
            f.release()
            yield b, res

    def close(self):
        try:
            if self.futures:
                self.client.cancel(self.futures)
        except Exception:  # pragma: no cover - the cluster may already be gone
            pass
        if self.own_client:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def _failure_row(spec, case, stage, message):
    row = {k: case[k] for k in ("case", "case_id", "group", "index", "grid_index", "sample")}
    for name, c in CONDITIONS.items():
        row[c.column] = case["values"].get(name)
    for var in list(spec["aircraft_columns"]) + list(SIM_VARIABLES):
        row[var] = case["values"].get(var)
    row.update({"success": False, "stage": stage, "message": message})
    return row


def _check_where(scheduler, workers):
    """Refuse contradictory or malformed scheduler/workers before anything is started."""
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool) or workers < 0):
        raise StudyError("", "workers", workers, "an integer >= 0 (0: in-process)")
    if isinstance(scheduler, str) and not scheduler:
        raise StudyError("", "scheduler", scheduler, "a Dask scheduler address, 'local' or 'inprocess'")
    if (
        scheduler is not None
        and workers is not None
        and not (isinstance(scheduler, str) and scheduler in ("local", "inprocess", "serial"))
    ):
        raise StudyError(
            "", "workers", workers, "sets the size of a local cluster; a given scheduler has its own workers"
        )


def _choose_executor(st: Study, todo, scheduler, workers):
    if isinstance(scheduler, str) and scheduler in ("inprocess", "serial"):
        return _InProcess()
    if scheduler is None:
        if workers == 0:
            return _InProcess()
        est = sum(_estimate(st.spec["groups"][_group_index(st.spec, c.group)]) for c in todo)
        if workers is None and est < _INPROCESS_BELOW_S:
            return _InProcess()
    return _Dask(scheduler, workers)


def _batch_size(st: Study, todo, n_workers, requested):
    if requested is not None:
        if not isinstance(requested, int) or isinstance(requested, bool) or requested < 1:
            raise StudyError("", "batch_size", requested, "an integer >= 1")
        return requested
    if st.spec.get("batch_size"):
        return st.spec["batch_size"]
    if not todo:
        return 1
    est = sum(_estimate(st.spec["groups"][_group_index(st.spec, c.group)]) for c in todo) / len(todo)
    b = max(1, math.ceil(_TASK_TARGET_S / max(est, 1e-6)))
    b = min(b, max(1, math.ceil(len(todo) / (4 * n_workers))))
    return min(b, 1000)
