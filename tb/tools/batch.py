"""``scomp batch``: many co-simulations (firmware x course x seed x switches) at once.

Each job is one ``scomp sim`` of one course (all its runs) in a process of its
own, so a firmware that never starts, a course that does not load or a
simulator that hangs fails only its own row. Jobs run on a local pool (one
worker per core by default) or, with ``--dask ADDRESS`` (``--dask local`` for a
local cluster of worker processes), on a Dask distributed cluster: the
scheduling is Dask's, the job function is the same.

A batch file (TOML) may give the lists instead of the flags::

    firmware = ["firmware/wallfollow.asm", "teams/*.asm"]   # globs allowed
    courses  = ["demo", "courses/straight.toml"]
    seeds    = [1, 2]
    switches = []          # raw switch words; empty = each run's own
    engine   = "rtl"       # or "iss"
    timeout_s = 900        # a job still running then is killed and reported
    jobs     = 0           # worker processes, 0 = one per core

Outputs in ``--out`` (default build/batch): ``summary.csv`` and ``summary.md``
(one row per run, then the firmware ranking) and each job's own folder.

Promises (docs/promises.md): every flag and batch-file key, the engine, every
firmware file and course name is checked before the first job starts (a
mistake is one line, exit 2, nothing run); relative paths (flags and the
batch file's lists) resolve against the caller's folder; the ``--out`` folder
is locked for the batch (a second batch into it is refused) and the previous
batch's summaries are removed before the first job; a firmware whose jobs all
failed (did not assemble, did not load) ranks below every firmware that ran;
the exit status is 1 when any job failed, else 0. SIGINT/SIGTERM (and a job's
time-out) stop each job's whole process group (``scomp sim`` and its GHDL):
SIGTERM first, SIGKILL after ``KILL_GRACE_S``; an interrupted batch still
writes its summaries, the jobs it did not finish marked ``aborted``.
"""
from __future__ import annotations

import csv
import glob
import io
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from scomp import ROOT
from scomp.errors import UserError

DEFAULT_TIMEOUT_S = 900.0
TIMEOUT_MAX_S = 7 * 24 * 3600.0
KILL_GRACE_S = 1.5           # SIGTERM, then SIGKILL this much later
JOBS_MAX = 256
SEED_MAX = 2**32 - 1
ENGINES = ("rtl", "iss")
_BATCH_KEYS = {"firmware", "courses", "seeds", "switches", "engine", "timeout_s", "jobs", "board"}
BOARDS = ("course", "seed", "seed-fixed")
SUMMARY_FILES = ("summary.csv", "summary.md", "index.html")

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
        "--out", job.out_dir, "--json", "--quiet",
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
                                cwd=ROOT, stdin=subprocess.DEVNULL, start_new_session=True)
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


def _where(path: Path | None, key: str, flag: str) -> str:
    return f"{path}: key {key!r}" if path is not None else flag


def _check_list(data: dict, key: str, path: Path, item_ok, what: str) -> list:
    v = data.get(key, [])
    if not isinstance(v, list):
        raise UserError(f"{path}: key {key!r} must be a list, not {type(v).__name__}")
    for i, x in enumerate(v):
        if not item_ok(x):
            shown = repr(x) if len(repr(x)) <= 40 else repr(x)[:37] + "..."
            raise UserError(f"{path}: key {key!r}: item {i + 1} ({shown}) is not {what}")
    return v


def _is_int(lo: int, hi: int):
    return lambda x: isinstance(x, int) and not isinstance(x, bool) and lo <= x <= hi


def _is_name(x) -> bool:
    return isinstance(x, str) and bool(x.strip()) and "\x00" not in x


def load_batch_file(path: Path) -> dict:
    """A batch file's table, every key checked (type, range), or UserError
    naming the file and the key."""
    from scomp.fileio import read_toml
    data = read_toml(path, "batch file")
    unknown = set(data) - _BATCH_KEYS
    if unknown:
        raise UserError(f"{path}: unknown key {sorted(unknown)[0]!r} (known: {', '.join(sorted(_BATCH_KEYS))})")
    _check_list(data, "firmware", path, _is_name, "a file name or pattern")
    _check_list(data, "courses", path, _is_name, "a course name or file")
    _check_list(data, "seeds", path, _is_int(0, SEED_MAX), f"a seed (an integer 0..{SEED_MAX})")
    _check_list(data, "switches", path, _is_int(0, 0x3FFFF), "a switch word (an integer 0..0x3FFFF)")
    if "engine" in data and data["engine"] not in ENGINES:
        raise UserError(f"{path}: key 'engine': {data['engine']!r} is not one of {', '.join(ENGINES)}")
    if "timeout_s" in data:
        t = data["timeout_s"]
        if (isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t)
                or not 0 < t <= TIMEOUT_MAX_S):
            raise UserError(f"{path}: key 'timeout_s': {t!r} is not a number of seconds "
                            f"(more than 0, at most {TIMEOUT_MAX_S:g})")
    if "board" in data and data["board"] not in BOARDS:
        raise UserError(f"{path}: key 'board': {data['board']!r} is not one of {', '.join(BOARDS)}")
    if "jobs" in data and not _is_int(0, JOBS_MAX)(data["jobs"]):
        raise UserError(f"{path}: key 'jobs': {data['jobs']!r} is not an integer 0..{JOBS_MAX}")
    return data


def _expand_firmware(items: list[str], where: str = "--firmware") -> list[str]:
    """Absolute paths of the firmware files (globs expanded against the caller's
    folder; a plain path not found there is looked for in the repository)."""
    out: list[str] = []
    for item in items:
        if any(c in item for c in "*?["):
            hits = sorted(glob.glob(item))
            if not hits:
                raise UserError(f"{where}: firmware pattern {item!r} matches no file")
        else:
            p = Path(item)
            if not p.is_file() and not p.is_absolute() and (ROOT / p).is_file():
                p = ROOT / p
            if not p.exists():
                raise UserError(f"{where}: {item}: no such firmware file")
            if not p.is_file():
                raise UserError(f"{where}: {item}: not a file")
            hits = [str(p)]
        out.extend(str(Path(h).resolve()) for h in hits)
    return out


def _resolve_course(item: str, where: str = "--course") -> str:
    """A course name (kept) or a path (made absolute against the caller's
    folder); UserError when neither exists."""
    from robot_model.course import course_path
    try:
        p = course_path(item)
    except UserError as e:
        raise UserError(f"{where}: {e}") from None
    path_like = Path(item).suffix == ".toml" or "/" in item or Path(item).exists()
    return str(p.resolve()) if path_like else item


def plan(args) -> tuple[list[Job], int]:
    """The jobs (firmware x course x seed x switches) and the number of workers;
    everything is checked here, before any job runs."""
    spec_path = Path(args.spec) if args.spec else None
    spec = load_batch_file(spec_path) if spec_path else {}
    fw_where = _where(spec_path, "firmware", "--firmware") if not args.firmware else "--firmware"
    firmware = _expand_firmware(list(args.firmware) or list(spec.get("firmware", []))
                                or ["firmware/wallfollow.asm"], fw_where)
    c_where = _where(spec_path, "courses", "--course") if not args.course else "--course"
    courses = [_resolve_course(c, c_where) for c in (list(args.course) or list(spec.get("courses", []))
                                                     or ["demo"])]
    seeds = list(args.seed) or list(spec.get("seeds", [])) or [1]
    switches: list[int | None] = list(args.switches) or list(spec.get("switches", [])) or [None]
    engine = spec.get("engine", args.engine) if args.engine == "rtl" else args.engine
    if engine not in ENGINES:
        raise UserError(f"--engine {engine!r}: give one of {', '.join(ENGINES)}")
    timeout_s = float(spec.get("timeout_s", DEFAULT_TIMEOUT_S))
    board = getattr(args, "board", None) or spec.get("board")
    jobs_n = args.jobs or int(spec.get("jobs", 0)) or (os.cpu_count() or 1)
    out = Path(args.out or ROOT / "build" / "batch").absolute()
    jobs = []
    for fw in firmware:
        for course in courses:
            for seed in seeds:
                for sw in switches:
                    i = len(jobs)
                    jobs.append(Job(i, fw, course, seed, sw, engine, str(out / f"job{i:03d}"), timeout_s,
                                    board))
    return jobs, max(1, min(jobs_n, len(jobs) or 1))


def _progress(done: int, total: int, failed: int, t0: float) -> None:
    if not sys.stderr.isatty():
        return
    width = 30
    filled = int(width * done / max(total, 1))
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} jobs"
                     f"  {failed} failed  {time.monotonic() - t0:6.0f} s")
    sys.stderr.flush()
    if done == total:
        sys.stderr.write("\n")


def _is_failed(rows: list[dict]) -> bool:
    return any(r["outcome"] in ("error", "aborted") for r in rows)


def execute(jobs: list[Job], n_workers: int, dask: str | None = None) -> list[dict]:
    """Run every job; on SIGINT/SIGTERM every running job is stopped, the rows
    so far (the rest ``aborted``) are kept in ``execute.partial`` and the
    interruption goes on."""
    rows: list[dict] = []
    t0 = time.monotonic()
    failed = 0
    _stopping.clear()
    execute.partial = rows                                  # type: ignore[attr-defined]
    if dask:
        try:
            from dask.distributed import Client, LocalCluster, as_completed as dask_completed
        except ImportError:
            raise UserError("--dask needs Dask distributed: .venv/bin/pip install 'dask[distributed]'") from None
        cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                               dashboard_address=None) if dask == "local" else None
        try:
            with Client(cluster if cluster is not None else dask) as client:
                futures = client.map(run_job, jobs, pure=False)
                for i, fut in enumerate(dask_completed(futures), 1):
                    got = fut.result()
                    failed += _is_failed(got)
                    rows.extend(got)
                    _progress(i, len(jobs), failed, t0)
        finally:
            if cluster is not None:
                cluster.close()
        return rows
    pool = ThreadPoolExecutor(max_workers=n_workers)
    futs = {pool.submit(run_job, j): j for j in jobs}
    taken: set = set()
    try:
        for i, fut in enumerate(as_completed(futs), 1):
            got = fut.result()
            taken.add(fut)
            failed += _is_failed(got)
            rows.extend(got)
            _progress(i, len(jobs), failed, t0)
    except BaseException:
        _stopping.set()
        pool.shutdown(wait=False, cancel_futures=True)
        stop_all()
        for fut, j in futs.items():
            if fut in taken:
                continue
            got = None
            if fut.done() and not fut.cancelled() and fut.exception() is None:
                got = fut.result()
            rows.extend(got or [{"firmware": j.firmware, "course": j.course, "seed": j.seed,
                                 "switches": "" if j.switches is None else f"0x{j.switches:04X}",
                                 "run": "*", "outcome": "aborted", "error": "the batch was interrupted"}])
        raise
    pool.shutdown(wait=True)
    return rows


def rank(rows: list[dict]) -> list[dict]:
    """One line per firmware: runs, finished, mean completeness/accuracy, total
    time; best first. A firmware none of whose jobs ran (all errors: it did
    not assemble, its course did not load) ranks below every one that ran;
    among the rest, fewer failed jobs rank higher on a tie."""
    by_fw: dict[str, list[dict]] = {}
    for r in rows:
        by_fw.setdefault(r["firmware"], []).append(r)
    table = []
    for fw, rs in by_fw.items():
        scored = [r for r in rs if r["outcome"] not in ("error", "aborted")]
        n = len(rs)
        table.append({
            "firmware": fw,
            "runs": n,
            "ran": len(scored),
            "finished": sum(r["outcome"] == "finished" for r in rs),
            "errors": sum(r["outcome"] in ("error", "aborted") for r in rs),
            "completeness_pct": round(sum(r.get("completeness_pct") or 0 for r in scored) / n, 1) if n else 0.0,
            "accuracy_pct": round(sum(r.get("accuracy_pct") or 0 for r in scored) / n, 1) if n else 0.0,
            "time_s": round(sum(r.get("time_s") or 0 for r in scored if r["outcome"] == "finished"), 1),
        })
    table.sort(key=lambda t: (t["ran"] == 0, -t["finished"], -t["completeness_pct"], -t["accuracy_pct"],
                              t["errors"], t["time_s"], t["firmware"]))
    for i, t in enumerate(table, 1):
        t["rank"] = i
    return table


_ROW_COLS = ["firmware", "course", "run", "seed", "switches", "outcome",
             "completeness_pct", "accuracy_pct", "time_s", "wall_s", "error"]
_RANK_COLS = ["rank", "firmware", "runs", "finished", "errors", "completeness_pct", "accuracy_pct", "time_s"]


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.1f}"
    return str(v)


def markdown(rows: list[dict], ranking: list[dict]) -> str:
    def table(cols, items):
        out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
        out += ["| " + " | ".join(_fmt(it.get(c)).replace("|", "/") for c in cols) + " |" for it in items]
        return "\n".join(out)
    return ("## Firmware ranking\n\n" + table(_RANK_COLS, ranking)
            + "\n\n## Runs\n\n" + table(_ROW_COLS, rows) + "\n")


def write_outputs(out: Path, rows: list[dict], ranking: list[dict]) -> None:
    from scomp.fileio import atomic_write, ensure_folder
    ensure_folder(out, "--out folder")
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=_ROW_COLS, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({c: _fmt(r.get(c)) for c in _ROW_COLS})
    atomic_write(out / "summary.csv", buf.getvalue())
    atomic_write(out / "summary.md", markdown(rows, ranking))


def _sort_rows(rows: list[dict]) -> None:
    rows.sort(key=lambda r: (r["firmware"], r["course"], str(r["run"]), r["seed"], r["switches"]))


def cli_batch(args) -> int:
    from scomp.fileio import FolderLock
    jobs, n_workers = plan(args)
    if not jobs:
        raise UserError("nothing to run")
    out = Path(args.out or ROOT / "build" / "batch").absolute()
    with FolderLock(out, "--out folder"):
        for name in SUMMARY_FILES:                # the previous batch's summaries go first
            try:
                (out / name).unlink()
            except FileNotFoundError:
                pass
            except OSError as e:
                from scomp.fileio import os_error
                raise os_error(out / name, e, "cannot remove the previous batch's summary") from None
        print(f"scomp batch: {len(jobs)} jobs on {n_workers} workers"
              + (f" (Dask {args.dask})" if args.dask else ""), file=sys.stderr)
        try:
            rows = execute(jobs, n_workers, args.dask)
        except BaseException:
            partial = list(getattr(execute, "partial", []))
            if partial:
                _sort_rows(partial)
                try:
                    write_outputs(out, partial, rank(partial))
                except (OSError, UserError):
                    pass
            raise
        _sort_rows(rows)
        ranking = rank(rows)
        write_outputs(out, rows, ranking)
        from tb.cosim.replay_index import find_runs, write_index
        index = write_index(out, f"scomp batch: {len(jobs)} jobs",
                            [(d, job.course) for job in jobs for d in find_runs(Path(job.out_dir))])
        print(markdown(rows, ranking))
        failed = [r for r in rows if r["outcome"] in ("error", "aborted")]
        print(f"wrote {out / 'summary.csv'}, {out / 'summary.md'} and {index} (every run's replay)",
              file=sys.stderr)
        if failed:
            n_jobs = len({(r["firmware"], r["course"], r["seed"], r["switches"]) for r in failed})
            print(f"scomp batch: {n_jobs} of {len(jobs)} jobs failed (outcome error in the summary)",
                  file=sys.stderr)
            return 1
    return 0
