"""``scomp batch``'s jobs: each one ``scomp sim`` in a process group of its own,
run on a local pool of threads (one per worker) or on a Dask cluster
(``pip install '.[cluster]'``), stopped as a whole on a time-out or an
interruption (tb/tools/batch.py's docstring has the promises).
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from scomp.util.resources import data_root
from scomp.util.errors import UserError
from tb.tools.progress import Progress

KILL_GRACE_S = 1.5           # SIGTERM, then SIGKILL this much later

# every job's child process, so an interruption can stop them all
_children: set[subprocess.Popen] = set()
_children_lock = threading.Lock()
_stopping = threading.Event()


@dataclass(frozen=True)
class Job:
    index: int
    firmware: str
    course: str
    seed: int
    switches: int | None
    engine: str
    out_dir: str
    timeout_s: float
    board: str | None = None        # None: each firmware's declared profile, else seed
    clk_hz: int = 100_000

    @property
    def label(self) -> str:
        sw = f" sw=0x{self.switches:04X}" if self.switches is not None else ""
        return f"{Path(self.firmware).name} / {self.course} / seed {self.seed}{sw}"


def _stop_group(proc: subprocess.Popen, grace_s: float = KILL_GRACE_S) -> None:
    """End a job's whole process group (``scomp sim`` and its simulator):
    SIGTERM, so it cleans up and writes an aborted result, then SIGKILL."""
    if proc.poll() is not None:
        return
    for sig, wait_s in ((signal.SIGTERM, grace_s), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(proc.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass
        try:
            proc.wait(timeout=wait_s)
            break
        except subprocess.TimeoutExpired:
            continue
    try:                                  # grandchildren that outlived the leader
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def stop_all(grace_s: float = KILL_GRACE_S) -> None:
    """Stop every running job (an interrupted batch)."""
    _stopping.set()
    with _children_lock:
        procs = list(_children)
    threads = [threading.Thread(target=_stop_group, args=(p, grace_s), daemon=True) for p in procs]
    for t in threads:
        t.start()
    for t in threads:
        t.join(grace_s + 6.0)


def run_job(job: Job) -> list[dict]:
    """Run one job in a child ``scomp sim`` process (its own process group);
    never raises (errors become rows)."""
    cmd = [
        sys.executable, "-m", "tb.cli", "sim",
        "--course", job.course, "--firmware", job.firmware,
        "--seed", str(job.seed), "--engine", job.engine,
        "--out", job.out_dir, "--clk-hz", str(job.clk_hz), "--json", "--quiet",
        "--jobs", "1",        # the batch's workers already fill the cores: a job's runs one after the other
    ]
    if job.switches is not None:
        cmd += ["--switches", str(job.switches)]
    if job.board is not None:
        cmd += ["--board", job.board]
    base = {"firmware": job.firmware, "course": job.course, "seed": job.seed,
            "switches": "" if job.switches is None else f"0x{job.switches:04X}"}
    t0 = time.monotonic()
    if _stopping.is_set():
        return [dict(base, run="*", outcome="aborted", error="the batch was interrupted", wall_s=0.0)]
    try:
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                cwd=data_root(), stdin=subprocess.DEVNULL, start_new_session=True)
    except OSError as e:
        return [dict(base, run="*", outcome="error", error=f"cannot start: {e}", wall_s=0.0)]
    with _children_lock:
        _children.add(proc)
    hung = False
    try:
        try:
            stdout, stderr = proc.communicate(timeout=job.timeout_s)
        except subprocess.TimeoutExpired:
            hung = True
            _stop_group(proc)
            stdout, stderr = proc.communicate()
    finally:
        with _children_lock:
            _children.discard(proc)
    if hung:
        return [dict(base, run="*", outcome="error",
                     error=f"hung: killed after {job.timeout_s:g} s", wall_s=time.monotonic() - t0)]
    if _stopping.is_set() and proc.returncode != 0:
        return [dict(base, run="*", outcome="aborted", error="the batch was interrupted",
                     wall_s=time.monotonic() - t0)]
    results = []
    for line in stdout.splitlines():
        line = line.strip()
        if line.startswith("{"):
            try:
                results.append(json.loads(line))
            except json.JSONDecodeError:
                pass
    rows = [dict(base, run=r.get("run", "?"), outcome=r.get("outcome", "?"),
                 completeness_pct=r.get("completeness_pct"), accuracy_pct=r.get("accuracy_pct"),
                 time_s=r.get("time_s"), wall_s=r.get("wall_s")) for r in results]
    if proc.returncode != 0 or not rows:
        msg = (stderr.strip().splitlines() or [f"exit code {proc.returncode}"])[-1]
        rows.append(dict(base, run="*", outcome="error", error=msg[:300], wall_s=time.monotonic() - t0))
    return rows


def _dask_client(dask: str, n_workers: int):
    """A Dask client of the scheduler at ``dask`` (or of a local cluster), and
    the cluster to close after it (None for a remote one)."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise UserError("--dask needs Dask distributed, an optional extra: "
                        ".venv/bin/pip install -e '.[cluster]' (or run without --dask)") from None
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                           dashboard_address=None) if dask == "local" else None
    return Client(cluster if cluster is not None else dask), cluster


def _execute_dask(jobs: list[Job], n_workers: int, dask: str, done) -> None:
    from dask.distributed import as_completed as dask_completed
    client, cluster = _dask_client(dask, n_workers)
    try:
        with client:
            for fut in dask_completed(client.map(run_job, jobs, pure=False)):
                done(fut.result())
    finally:
        if cluster is not None:
            cluster.close()


def _aborted_rows(j: Job) -> list[dict]:
    return [{"firmware": j.firmware, "course": j.course, "seed": j.seed,
             "switches": "" if j.switches is None else f"0x{j.switches:04X}",
             "run": "*", "outcome": "aborted", "error": "the batch was interrupted"}]


def execute(jobs: list[Job], n_workers: int, dask: str | None = None) -> list[dict]:
    """Run every job (jobs done / total on a progress bar); on SIGINT/SIGTERM
    every running job is stopped, the rows so far (the rest ``aborted``) are
    kept in ``execute.partial`` and the interruption goes on."""
    rows: list[dict] = []
    _stopping.clear()
    execute.partial = rows                                  # type: ignore[attr-defined]
    with Progress("batch", len(jobs), "jobs") as bar:
        def done(got: list[dict]) -> None:
            rows.extend(got)
            bar.advance()
        if dask:
            _execute_dask(jobs, n_workers, dask, done)
            return rows
        pool = ThreadPoolExecutor(max_workers=n_workers)
        futs = {pool.submit(run_job, j): j for j in jobs}
        taken: set = set()
        try:
            for fut in as_completed(futs):
                taken.add(fut)
                done(fut.result())
        except BaseException:
            _stopping.set()
            pool.shutdown(wait=False, cancel_futures=True)
            stop_all()
            for fut, j in futs.items():
                if fut not in taken:
                    ok = fut.done() and not fut.cancelled() and fut.exception() is None
                    rows.extend((fut.result() if ok else None) or _aborted_rows(j))
            raise
        pool.shutdown(wait=True)
    return rows
