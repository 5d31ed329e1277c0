"""``scomp compare``: both firmwares x every course in ``courses/`` x the sonar presets.

Every run of every course is co-simulated with the seed's firmware
(``firmware/wallfollow.asm``) and the improved one (``firmware/wallfollow_v2.asm``),
in the ``ideal`` and the ``realistic`` sonar preset, on the chosen engine
(``--engine iss`` by default: fast; ``rtl`` gives the same results, slowly).
Outputs in ``--out`` (default ``build/compare``):

* ``compare.md`` and ``compare.csv``: one row per firmware x course x run x
  preset (completeness, accuracy, time, outcome), then a summary per
  firmware and preset;
* ``paths.png``: one panel per course run (rows) and sonar preset (columns),
  the walls and both firmwares' paths drawn over each other;
* ``runs/<firmware>/<preset>/<course>/<run>/``: each run's own files
  (result.json, trajectory.csv, path.png, board.log) as ``scomp sim`` writes them.

Courses the firmwares were not tuned on: with ``COMPARE_VARIANTS=N`` (or
``A-B``) in the environment, more courses are generated (seeds 1..N or A..B,
:func:`variant_course`:
4 to 6 sections of 100-160 cm, corners of 80, 90 or 100 degrees either way,
the robot started 17, 20 or 23 cm from the wall and 0 or 5 degrees off
parallel, inside a room) into ``<out>/variants/`` and compared as well.
``COMPARE_JOBS`` sets the number of worker processes (default one per core).

A run that fails (an error in the engine) becomes a row with outcome
``error`` and the message; the other runs go on.  The three summary files
are written to temporary files and renamed, so a half-written table is never
left behind.
"""
from __future__ import annotations

import csv
import io
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from scomp import ROOT
from scomp.errors import UserError

FIRMWARES = ("firmware/wallfollow.asm", "firmware/wallfollow_v2.asm")
PRESETS = ("ideal", "realistic")
COLUMNS = ("firmware", "course", "run", "sonar", "completeness_pct", "accuracy_pct", "time_s",
           "time", "outcome", "sections_done", "sections", "max_error_cm", "seed", "engine")
PATH_EVERY = 5               # keep every 5th trajectory row (100 ms) for the picture


@dataclass(frozen=True)
class Case:
    """One co-simulation: a firmware, a course file, one of its runs, a sonar preset."""
    firmware: str            # path (as given)
    course: str              # path of the course file
    run: str                 # run name
    preset: str

    @property
    def label(self) -> str:
        return f"{Path(self.firmware).name} / {Path(self.course).stem} / {self.run} / {self.preset}"


def _safe(name: str) -> str:
    from robot_model.course import safe_name
    return safe_name(name)


def plan(courses: Sequence[Path], firmwares: Sequence[str] = FIRMWARES,
         presets: Sequence[str] = PRESETS) -> list[Case]:
    """Every firmware x course run x preset, courses loaded (and so checked) first."""
    from robot_model.config import load_robot
    from robot_model.course import load_course
    robot = load_robot()
    for p in presets:
        robot.preset(p)                      # an unknown preset fails before anything runs
    for fw in firmwares:
        if not _resolve(fw).is_file():
            raise UserError(f"{fw}: no such firmware file")
    cases = []
    for path in courses:
        course = load_course(path, robot)
        for run in course.runs:
            for preset in presets:
                for fw in firmwares:
                    cases.append(Case(str(fw), str(path), run.name, preset))
    return cases


def _resolve(fw: str) -> Path:
    p = Path(fw)
    return p if p.is_absolute() or p.is_file() else ROOT / p


def run_dir(out: Path, case: Case) -> Path:
    return (out / "runs" / Path(case.firmware).stem / case.preset / _safe(Path(case.course).stem)
            / _safe(case.run))


_IN_CASE = False          # a worker process is inside run_case


def _worker_sigterm(signum, frame) -> None:
    """A worker's SIGTERM: inside a run, the run ends through ``finally``
    (an aborted result, simulators ended); idle, the worker just exits."""
    if _IN_CASE:
        from scomp.signals import Terminated
        raise Terminated(signum)
    os._exit(128 + signum)


def _worker_init() -> None:
    import signal
    signal.signal(signal.SIGTERM, _worker_sigterm)
    signal.signal(signal.SIGINT, signal.SIG_IGN)     # Ctrl-C: the main process stops the workers


def run_case(case: Case, engine: str, out: str, seed: int = 1, clk_hz: int = 100_000,
             board: str | None = None) -> dict:
    """:func:`_run_case`, marked as running for the worker's SIGTERM handler."""
    global _IN_CASE
    _IN_CASE = True
    try:
        return _run_case(case, engine, out, seed, clk_hz, board)
    finally:
        _IN_CASE = False


def _run_case(case: Case, engine: str, out: str, seed: int = 1, clk_hz: int = 100_000,
              board: str | None = None) -> dict:
    """Co-simulate one case; the result dict (as result.json) plus ``path``:
    the robot centre's (x, y) in cm every 100 ms.  Errors become a result
    with outcome ``error``.  ``board``: the profile (None: the firmware's
    declared one, else seed, as ``scomp sim`` chooses)."""
    t0 = time.perf_counter()
    try:
        from tb.cosim.session import CosimSession
        from tb.tools.sim import DEFAULT_BOARD, firmware_board, load_firmware
        d = run_dir(Path(out), case)
        fw = _resolve(case.firmware)
        words, mif_path = load_firmware(fw, d)
        profile = board or firmware_board(mif_path) or DEFAULT_BOARD
        session = CosimSession(case.course, case.run, firmware=case.firmware, sonar_preset=case.preset,
                               seed=seed, clk_hz=clk_hz, out_dir=d, progress=False, board=profile)
        from scomp.signals import Terminated
        try:
            if engine == "iss":
                from tb.cosim.iss_engine import run_session_iss
                result = run_session_iss(session, words, profile=profile)
            else:
                from tb.cosim.rtl_engine import run_session_rtl
                result = run_session_rtl(session, mif_path, profile=profile)
        except (KeyboardInterrupt, Terminated):   # docs/promises.md: an aborted result, then stop
            try:
                session.abort(engine)
            except Exception:
                pass
            raise
        result["path"] = _read_path(d / "trajectory.csv")
        from tb.cosim.replay import try_write_replay
        try_write_replay(d, case.course)     # the course file: variant courses are not in courses/
    except Exception as e:                   # one broken run must not stop the comparison
        result = {"outcome": "error", "error": f"{type(e).__name__}: {e}", "completeness_pct": 0.0,
                  "accuracy_pct": 0.0, "time_s": None, "sections": [], "seed": seed,
                  "engine": engine, "path": []}
    result.update({"firmware": case.firmware, "course_file": case.course, "run": case.run,
                   "sonar": case.preset, "wall_s_total": round(time.perf_counter() - t0, 3)})
    result.setdefault("course", Path(case.course).stem)
    return result


def _read_path(traj: Path) -> list[tuple[float, float]]:
    pts = []
    with open(traj, newline="") as f:
        r = csv.DictReader(f)
        for i, row in enumerate(r):
            if i % PATH_EVERY == 0:
                pts.append((float(row["x_cm"]), float(row["y_cm"])))
    return pts


def execute(cases: Sequence[Case], engine: str, out: Path, jobs: int = 0, seed: int = 1,
            clk_hz: int = 100_000, board: str | None = None) -> list[dict]:
    """Run every case (in worker processes when ``jobs`` > 1; 0 = one per core)."""
    jobs = jobs or os.cpu_count() or 1
    if engine == "rtl":
        from tb.cosim.rtl_engine import build_board
        build_board()                        # once, before the workers share it
    args = [(c, engine, str(out), seed, clk_hz, board) for c in cases]
    if jobs <= 1 or len(cases) <= 1:
        return [run_case(*a) for a in args]
    ex = ProcessPoolExecutor(max_workers=min(jobs, len(cases)), initializer=_worker_init)
    try:
        futures = [ex.submit(run_case, *a) for a in args]
        results = [f.result() for f in futures]
    except BaseException:                    # SIGINT/SIGTERM: end the workers now, not after their runs
        stop_workers(ex)
        raise
    ex.shutdown(wait=True)
    # a run that failed beside others (e.g. GHDL rebuilding the board for two
    # workers at once after an RTL source changed) is tried once more, alone
    for i, r in enumerate(results):
        if r.get("outcome") == "error":
            results[i] = run_case(*args[i])
    return results


def stop_workers(ex: ProcessPoolExecutor, grace_s: float = 2.0) -> None:
    """Cancel what has not started; SIGTERM each worker process (its run ends
    through ``finally``: simulators killed, temporary folders removed), SIGKILL
    after ``grace_s``."""
    procs = list((getattr(ex, "_processes", None) or {}).values())
    ex.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        try:
            p.terminate()
        except (OSError, ValueError, AttributeError):
            pass
    deadline = time.monotonic() + grace_s
    for p in procs:
        p.join(max(0.0, deadline - time.monotonic()))
        if p.is_alive():
            p.kill()
            p.join(1.0)


# ------------------------------------------------------------------ table
def _mmss(t: float | None) -> str:
    if t is None:
        return "-"
    s = int(round(t))
    return f"{s // 60}:{s % 60:02d}"


def rows_of(results: Sequence[dict]) -> list[dict]:
    rows = []
    for r in results:
        secs = r.get("sections", [])
        errs = [s["max_error_cm"] for s in secs if s.get("max_error_cm") is not None]
        rows.append({
            "firmware": Path(r["firmware"]).name, "course": r.get("course"), "run": r["run"],
            "sonar": r["sonar"], "completeness_pct": r.get("completeness_pct", 0.0),
            "accuracy_pct": r.get("accuracy_pct", 0.0), "time_s": r.get("time_s"),
            "time": _mmss(r.get("time_s")) if r.get("outcome") != "error" else "-",
            "outcome": r.get("outcome") if r.get("outcome") != "error" else f"error: {r.get('error')}",
            "sections_done": sum(1 for s in secs if s.get("completed")), "sections": len(secs),
            "max_error_cm": max(errs) if errs else None, "seed": r.get("seed"),
            "engine": r.get("engine")})
    return rows


def summary(rows: Sequence[dict]) -> list[dict]:
    """Per firmware and preset: runs finished, no collision, mean completeness
    and accuracy, runs at 100 % / 100 %, total time of the finished runs."""
    keys = sorted({(r["firmware"], r["sonar"]) for r in rows})
    out = []
    for fw, preset in keys:
        rs = [r for r in rows if r["firmware"] == fw and r["sonar"] == preset]
        n = len(rs)
        out.append({
            "firmware": fw, "sonar": preset, "runs": n,
            "finished": sum(r["outcome"] == "finished" for r in rs),
            "collisions": sum(r["outcome"] == "collision" for r in rs),
            "perfect": sum(r["completeness_pct"] == 100 and r["accuracy_pct"] == 100 for r in rs),
            "completeness_pct": sum(r["completeness_pct"] for r in rs) / n,
            "accuracy_pct": sum(r["accuracy_pct"] for r in rs) / n,
            "time_finished": _mmss(sum(r["time_s"] or 0 for r in rs if r["outcome"] == "finished"))})
    return out


def markdown(rows: Sequence[dict], title: str = "") -> str:
    buf = io.StringIO()
    if title:
        buf.write(f"{title}\n\n")
    buf.write("| course | run | sonar | firmware | completeness | accuracy | time | outcome |\n")
    buf.write("|---|---|---|---|---:|---:|---:|---|\n")
    for r in sorted(rows, key=lambda r: (r["course"], r["run"], r["sonar"], r["firmware"])):
        out = r["outcome"]
        if out not in ("finished", "error") and not out.startswith("error"):
            out += f" ({r['sections_done']}/{r['sections']} sections)"
        buf.write(f"| {r['course']} | {r['run']} | {r['sonar']} | {r['firmware']} | "
                  f"{r['completeness_pct']:.0f}% | {r['accuracy_pct']:.0f}% | {r['time']} | {out} |\n")
    buf.write("\n| firmware | sonar | runs | finished | collisions | 100%/100% | mean completeness "
              "| mean accuracy | time of the finished runs |\n")
    buf.write("|---|---|---:|---:|---:|---:|---:|---:|---:|\n")
    for s in summary(rows):
        buf.write(f"| {s['firmware']} | {s['sonar']} | {s['runs']} | {s['finished']} | {s['collisions']} | "
                  f"{s['perfect']} | {s['completeness_pct']:.0f}% | {s['accuracy_pct']:.0f}% | "
                  f"{s['time_finished']} |\n")
    return buf.getvalue()


def csv_text(rows: Sequence[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in COLUMNS})
    return buf.getvalue()


# ------------------------------------------------------------------ picture
FW_COLOURS = ("tab:orange", "tab:blue", "tab:green", "tab:purple")


def plot_grid(results: Sequence[dict], path: Path) -> None:
    """One panel per (course, run) row and preset column; every firmware's path in it."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from robot_model.course import load_course

    runs = sorted({(r["course_file"], r["run"]) for r in results},
                  key=lambda k: (Path(k[0]).stem, k[1]))
    presets = [p for p in PRESETS if any(r["sonar"] == p for r in results)]
    presets += sorted({r["sonar"] for r in results} - set(presets))
    fws = list(dict.fromkeys(r["firmware"] for r in results))
    courses = {cf: load_course(cf) for cf, _ in runs}
    fig, axes = plt.subplots(len(runs), len(presets), figsize=(5.0 * len(presets), 4.2 * len(runs)),
                             squeeze=False)
    for i, (cf, run) in enumerate(runs):
        course = courses[cf]
        followed = course.walls[course.run(run).follow].points_cm
        for j, preset in enumerate(presets):
            ax = axes[i][j]
            for s in course.segments_cm():
                ax.plot([s[0], s[2]], [s[1], s[3]], color="0.3", lw=1.2)
            ax.plot(followed[:, 0], followed[:, 1], color="k", lw=2.2)
            st = course.run(run).start
            ax.plot([st.x_cm], [st.y_cm], "k^", ms=6)
            notes = []
            for k, fw in enumerate(fws):
                r = next((x for x in results if x["course_file"] == cf and x["run"] == run
                          and x["sonar"] == preset and x["firmware"] == fw), None)
                if r is None:
                    continue
                pts = r.get("path") or []
                if pts:
                    xs, ys = zip(*pts)
                    ax.plot(xs, ys, color=FW_COLOURS[k % len(FW_COLOURS)], lw=1.1,
                            label=Path(fw).stem)
                    if r.get("outcome") == "collision":
                        ax.plot([xs[-1]], [ys[-1]], "x", color="red", ms=9, mew=2)
                notes.append(f"{Path(fw).stem}: {r.get('completeness_pct', 0):.0f}/"
                             f"{r.get('accuracy_pct', 0):.0f}% {_mmss(r.get('time_s'))} {r.get('outcome')}")
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title(f"{Path(cf).stem} / {run} / {preset}", fontsize=9)
            ax.text(0.01, 0.01, "\n".join(notes), transform=ax.transAxes, fontsize=7,
                    va="bottom", ha="left", bbox={"fc": "white", "alpha": 0.7, "lw": 0})
            ax.tick_params(labelsize=7)
            if i == 0 and j == 0:
                ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    plt.close(fig)
    from tb.cosim.outputs import atomic_write
    atomic_write(path, buf.getvalue())


# ------------------------------------------------------------------ command
def write_outputs(out: Path, results: Sequence[dict], title: str) -> list[dict]:
    from tb.cosim.outputs import atomic_write
    rows = rows_of(results)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write(out / "compare.md", markdown(rows, title))
    atomic_write(out / "compare.csv", csv_text(rows))
    plot_grid(results, out / "paths.png")
    from tb.cosim.replay_index import write_index
    write_index(out, title or "scomp compare")   # every run's replay, with its score
    return rows


def _polyline(lengths: Sequence[float], turns: Sequence[float]) -> list[tuple[float, float]]:
    x = y = h = 0.0
    pts = [(0.0, 0.0)]
    for i, length in enumerate(lengths):
        x += length * math.cos(math.radians(h))
        y += length * math.sin(math.radians(h))
        pts.append((round(x, 2), round(y, 2)))
        if i < len(turns):
            h += turns[i]
    return pts


def _seg_gap(a, b, c, d) -> float:
    def pd(p, a, b):
        dx, dy = b[0] - a[0], b[1] - a[1]
        t = max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)))
        return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)
    return min(pd(a, c, d), pd(b, c, d), pd(c, a, b), pd(d, a, b))


def variant_course(seed: int) -> str:
    """A course TOML the firmwares were not tuned on (deterministic in ``seed``):
    one wall of 4-6 sections, 100-160 cm long, turning 90 degrees +- 0 or 10
    either way (no two sections nearer than 90 cm unless they meet), in a room
    150 cm round it; both faces followed, started 17/20/23 cm from the wall
    and 0 or +-5 degrees off parallel."""
    import random
    rnd = random.Random(seed)
    while True:
        n = rnd.randint(4, 6)
        lengths = [rnd.choice([100, 110, 122, 140, 160]) for _ in range(n)]
        turns = [rnd.choice([-90, 90]) + rnd.choice([0, 0, 0, -10, 10]) for _ in range(n - 1)]
        pts = _polyline(lengths, turns)
        segs = list(zip(pts[:-1], pts[1:]))
        if all(_seg_gap(*segs[i], *segs[j]) >= 90 for i in range(len(segs))
               for j in range(i + 2, len(segs))):
            break
    d = rnd.choice([17, 20, 23]) + 10
    head = rnd.choice([0, 0, -5, 5])
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    x0, x1, y0, y1 = min(xs) - 150, max(xs) + 150, min(ys) - 150, max(ys) + 150
    wall = ", ".join(f"[{x:g}, {y:g}]" for x, y in pts)
    return (f'name = "variant{seed}"\n'
            f'description = "generated by tb/tools/compare.py variant_course({seed})"\n'
            "time_limit_s = 300\n\n"
            f'[[walls]]\nid = "W"\npoints_cm = [{wall}]\n\n'
            f'[[walls]]\nid = "room"\npoints_cm = [[{x0:g}, {y0:g}], [{x1:g}, {y0:g}], [{x1:g}, {y1:g}], '
            f"[{x0:g}, {y1:g}], [{x0:g}, {y0:g}]]\n\n"
            f'[[runs]]\nname = "Right Wall"\nside = "right"\nfollow = "W"\n'
            f"start = {{ x_cm = 15, y_cm = {d}, heading_deg = {head} }}\nswitches = 0x0020\n\n"
            f'[[runs]]\nname = "Left Wall"\nside = "left"\nfollow = "W"\n'
            f"start = {{ x_cm = 15, y_cm = {-d}, heading_deg = {-head} }}\nswitches = 0x0420\n")


def variant_seeds(text: str) -> list[int]:
    """``COMPARE_VARIANTS``: ``N`` (seeds 1..N) or ``A-B`` (seeds A..B)."""
    try:
        if len(text) > 40:
            raise ValueError
        if "-" in text:
            a, b = (int(x) for x in text.split("-", 1))
            seeds = list(range(a, b + 1)) if 0 <= b - a < 10_000 else None
        else:
            n = int(text) if text.strip() else 0
            seeds = list(range(1, n + 1)) if 0 <= n <= 10_000 else None
        if seeds is None:
            raise ValueError
        return seeds
    except ValueError:
        raise UserError(f"COMPARE_VARIANTS={text!r}: give N or A-B (seeds of generated courses, at most 10000)") from None


def write_variants(folder: Path, seeds: Sequence[int]) -> list[Path]:
    from tb.cosim.outputs import atomic_write
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for seed in seeds:
        p = folder / f"variant{seed}.toml"
        atomic_write(p, variant_course(seed))
        out.append(p)
    return out


def course_files(folder: Path | None = None) -> list[Path]:
    folder = folder or ROOT / "courses"
    files = sorted(folder.glob("*.toml"))
    if not files:
        raise UserError(f"{folder}: no course files (*.toml) to compare on")
    return files


OUTPUT_FILES = ("compare.md", "compare.csv", "paths.png", "index.html")


def cli_compare(args) -> int:
    """``scomp compare --out DIR [--engine iss|rtl]``.  The --out folder is
    locked for the comparison and its previous summary files are removed
    before the first run (docs/promises.md)."""
    from scomp.fileio import FolderLock, ensure_folder, os_error
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: exists and is not a folder")
    engine = getattr(args, "engine", None) or "iss"
    courses = course_files(getattr(args, "courses_dir", None))
    var_text = os.environ.get("COMPARE_VARIANTS", "")
    seeds = variant_seeds(var_text)
    n_var = len(seeds)
    jobs_text = os.environ.get("COMPARE_JOBS", "0") or "0"
    try:
        n_jobs = int(jobs_text)
        if not 0 <= n_jobs <= 256:
            raise ValueError
    except ValueError:
        raise UserError(f"COMPARE_JOBS={jobs_text!r}: give a number of worker processes 0..256") from None
    ensure_folder(out, "--out folder")
    with FolderLock(out, "--out folder"):
        for name in OUTPUT_FILES:
            try:
                (out / name).unlink()
            except FileNotFoundError:
                pass
            except OSError as e:
                raise os_error(out / name, e, "cannot remove the previous comparison's file") from None
        if seeds:
            courses += write_variants(out / "variants", seeds)
        cases = plan(courses)
        t0 = time.perf_counter()
        print(f"scomp compare: {len(cases)} runs ({len(FIRMWARES)} firmwares x {len(courses)} courses x "
              f"their runs x {len(PRESETS)} sonar presets) on the {engine} engine ...", flush=True)
        results = execute(cases, engine, out, jobs=n_jobs, board=getattr(args, "board", None))
        title = (f"Both firmwares on every course in courses/{f' and {n_var} variants' if n_var else ''} "
                 f"(engine {engine}, seed 1, 100000 Hz, "
                 f"`{'COMPARE_VARIANTS=%s ' % var_text if n_var else ''}scomp compare --engine {engine}`)")
        rows = write_outputs(out, results, title)
    print(markdown(rows, title), end="")
    print(f"outputs: {out}/compare.md, compare.csv, paths.png, index.html (replays), runs/  "
          f"({time.perf_counter() - t0:.0f} s)")
    bad = [r for r in rows if r["outcome"].startswith("error")]
    return 1 if bad else 0
