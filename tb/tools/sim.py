"""``scomp sim``: co-simulate firmware driving the AmigoBot round a course.

Resolves the course (a name in ``courses/`` or a path) and checks it, and the
robot file, before anything runs; assembles the firmware (default
``firmware/wallfollow.asm``; a ``.mif`` is taken as it is); runs every run of
the course (or the one named) with the chosen engine; prints a results table
in the shape of the seed's Table 1 and leaves each run's files in
``<out>/<course>/<run>/`` (result.json, trajectory.csv, path.png, board.log,
and with ``--waves`` rtl.fst (or rtl.vcd) and waves.gtkw); with another
firmware than the default, in ``<out>/<course>@<firmware>/<run>/``, so two
firmwares' results sit side by side.  The assembler's warnings are printed
once, each ``FILE:LINE: warning: ...``, for the run's board profile.
``--strict``: exit 1 unless every run finished (docs/promises.md).

Two clocks, named the same in every output: the **stopwatch** (``time_s``,
the table's Time column) is robot time from the robot's first motion to the
end, as the lab timed a run; **sim t** (``sim_time_s``, ``end.t_s``) is
simulated time from reset (power-on), which includes the seconds before the
operator's keys start the robot.
"""
from __future__ import annotations

import logging
import os
import sys
from pathlib import Path
from typing import Sequence

from scomp.board_map import check_clk_hz
from scomp.util.errors import UserError
from scomp.util.resources import data_file, data_root
from scomp.util.fileio import atomic_write_all
from tb.tools.table import mmss, table

log = logging.getLogger(__name__)

from tb.cosim.session import DEFAULT_FIRMWARE  # noqa: E402,F401  (its home; named here for the tools)
DEFAULT_CLK_HZ = 100_000
DEFAULT_OUT = "build/sim"


def _firmware_path(name: str | None) -> Path:
    if not name:
        return data_root() / DEFAULT_FIRMWARE
    p = data_file(name)
    if not p.is_file():
        raise UserError(f"{name}: no such firmware file{firmware_hint(name)}")
    return p


def firmware_hint(name: str) -> str:
    """" (did you mean ...)" for a firmware file that does not exist (scomp.util.hints.file_hint)."""
    from scomp.util.hints import file_hint
    return file_hint(name, data_root())


def is_default_firmware(p: Path) -> bool:
    try:
        return p.resolve() == (data_root() / DEFAULT_FIRMWARE).resolve()
    except OSError:
        return False


def course_folder(out_root: Path, course, fw: Path) -> Path:
    """``<out>/<course>`` for the default firmware, ``<out>/<course>@<firmware stem>``
    for another one (so two firmwares' results sit side by side)."""
    name = course.safe_name
    if not is_default_firmware(fw):
        import re
        name += "@" + (re.sub(r"[^A-Za-z0-9_.+-]+", "_", fw.stem) or "firmware")
    return Path(out_root) / name


def _label(p: Path) -> str:
    """How result.json names the firmware: relative to the repository or the
    working directory when it is inside one of them."""
    for base in (data_root(), Path.cwd()):
        try:
            return str(p.resolve().relative_to(base.resolve()))
        except ValueError:
            pass
    return str(p)


def load_firmware(path: Path, mif_dir: Path, board: str | None = None,
                  warn: bool = True) -> tuple[list[int], Path]:
    """The firmware's 1024 words and a .mif of it (written to ``mif_dir`` when
    the source is assembly; the .mif carries the declared board profile).
    ``warn``: print the assembler's warnings (as on the board ``board``, else
    the declared profile, else seed) to stderr, each ``FILE:LINE: warning: ...``."""
    from scomp.toolchain import mif
    if path.suffix.lower() == ".mif":
        return list(mif.read_mif(path)), path
    from scomp.toolchain.asm import assemble_file
    prog = assemble_file(path)
    if warn:
        print_warnings(prog.warnings_for(board or prog.board or DEFAULT_BOARD))
    out = mif_dir / (path.stem + ".mif")
    mif_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_all({out: prog.mif_text()})
    return list(prog.words), out


def print_warnings(warnings: Sequence[str]) -> None:
    """The assembler's warnings, logged one a line (on stderr, shown even with -q)."""
    for w in warnings:
        log.warning(w)


def firmware_warnings(path: Path, board: str | None = None) -> list[str]:
    """The assembler's warnings of a firmware source (none for a .mif); the
    batch and compare print them once per firmware before their jobs start."""
    if path.suffix.lower() == ".mif":
        return []
    from scomp.toolchain.asm import assemble_file
    from scomp.toolchain.asm_program import AsmErrors
    try:
        prog = assemble_file(path)
    except AsmErrors:
        return []                         # the job reports the errors
    return prog.warnings_for(board or prog.board or DEFAULT_BOARD)


def firmware_board(mif_path: Path) -> str | None:
    """The board profile a firmware declares (from its .mif), None if none."""
    from scomp.toolchain import mif
    return mif.read_mif_board(mif_path)


DEFAULT_BOARD = "seed"


def format_table(results: Sequence[dict], title: str | None = None) -> str:
    """A results table in the shape of the seed's Table 1: one row per run
    (completeness, accuracy, time m:ss), the outcome beside it, and the total
    time.  Rows are labelled by run, or by ``course / run`` when the results
    come from more than one course."""
    results = list(results)
    if not results:
        return "(no runs)\n"
    courses = {r.get("course") for r in results}
    many = len(courses) > 1
    if title is None:
        first = results[0]
        title = (f"Results of wall following: {', '.join(sorted(map(str, courses)))}  "
                 f"({first.get('firmware')}, engine {first.get('engine', '?')}, seed {first.get('seed')}"
                 f", {first.get('clk_hz')} Hz)")
    rows = []
    for r in results:
        out = r.get("outcome", "?")
        if out != "finished":
            done = sum(1 for s in r.get("sections", []) if s.get("completed"))
            out += f" ({done}/{len(r.get('sections', []))} sections, at sim t {r.get('sim_time_s', 0):.1f} s)"
        rows.append([f"{r.get('course')} / {r.get('run')}" if many else str(r.get("run")),
                     f"{r.get('completeness_pct', 0):.0f}%", f"{r.get('accuracy_pct', 0):.0f}%",
                     mmss(r.get("time_s")), out])
    rows.append(["Total Time", "", "", mmss(sum(r.get("time_s") or 0.0 for r in results)), ""])
    return table(["", "Completeness (%)", "Accuracy (%)", "Time (min:sec)", "Outcome"], rows, "lrrrl",
                 title=title) + CLOCKS_NOTE


#: Under every results table: which clock each time is.
CLOCKS_NOTE = ("Time = the stopwatch: robot time from the robot's first motion to the end (as the lab "
               "timed it; result.json time_s). sim t = simulated time from reset (sim_time_s).\n")


#: The 2011 report's Table 1 (its final demonstration): (completeness %, accuracy %, time s),
#: expected from lab test runs and actual at the demo. (The report's actual total, 6:15,
#: is misadded: 1:23 + 5:52 = 7:15, which is what the comparison prints.)
SEED_TABLE1 = {
    "Right Wall": {"exp": (100, 100, 75), "act": (100, 100, 83)},
    "Left Wall": {"exp": (100, 100, 75), "act": (100, 0, 352)},
}


def format_seed_comparison(results: Sequence[dict]) -> str:
    """Our demo results beside the seed's Table 1 (expected, actual, ours); empty
    when no result is a demo run the seed reported."""
    rows = [r for r in results if r.get("course") == "demo" and r.get("run") in SEED_TABLE1]
    if not rows:
        return ""
    cells, tot = [], [0.0, 0.0, 0.0]
    for r in rows:
        seed = SEED_TABLE1[r["run"]]
        ours = (r.get("completeness_pct") or 0, r.get("accuracy_pct") or 0, r.get("time_s") or 0.0)
        times = (seed["exp"][2], seed["act"][2], ours[2])
        for i, t in enumerate(times):
            tot[i] += t
        cells.append([r["run"], *(f"{v:.0f}%" for k in range(2) for v in (seed["exp"][k], seed["act"][k], ours[k])),
                      *map(mmss, times)])
    cells.append(["Total Time", *[""] * 6, *map(mmss, tot)])
    sub = ["Exp.", "Act.", "Ours"]
    return table([["", "Completeness (%)", "", "", "Accuracy (%)", "", "", "Time (min:sec)", "", ""],
                  ["", *sub * 3]], cells, "l" + "r" * 9,
                 title="Beside the 2011 report's Table 1 (Exp. and Act. are the seed's; Ours is this run):")


def _run_one(engine: str, session, words: list[int], mif_path: Path, board: str,
             position: int | None = None, leave: bool = True) -> dict:
    """One run on ``engine``, its robot time on a progress bar (tb/tools/progress.py);
    ``position``/``leave``: the bar's line and whether it stays (runs at once: its own
    line, cleared at the end)."""
    from tb.tools.progress import Progress
    with Progress(f"sim {session.run.name}", session.time_limit_s, "s robot time", decimals=1,
                  poll=lambda: session.t_s, position=position, leave=leave):
        from tb.tools import engines
        return engines.get(engine).run_session(session, words, mif_path, board)


def _aborted(session, out_dir: Path, course, run, fw: Path, args, engine: str) -> None:
    """An interrupted run leaves result.json with ``"outcome": "aborted"``
    (docs/promises.md), even when it was interrupted before it began."""
    from scomp.util.fileio import atomic_write, json_text
    try:
        if session is not None:
            session.abort(engine)
        else:
            atomic_write(out_dir / "result.json", json_text(
                {"course": course.name, "run": run.name, "firmware": _label(fw), "outcome": "aborted",
                 "seed": args.seed, "engine": engine, "sim_time_s": 0.0}, indent=1) + "\n")
    except Exception:
        pass


#: the engines whose simulator is a process of its own (the plant's Python costs this
#: process about a tenth of a core per run): ``scomp sim`` runs a course's runs at once
#: on them (``--jobs``). The ISS is Python in this process (one core whatever the threads).
CONCURRENT_ENGINES = ("rtl", "verilator")
#: seconds an interrupted or failed ``scomp sim`` waits for its other runs to stop (their
#: simulators ended every second meanwhile) and write their aborted results
STOP_WAIT_S = 30.0


def sim_jobs(asked: int | None, engine: str, n_runs: int) -> int:
    """How many runs at once: ``asked`` (0/None = one per core), at most ``n_runs``; 1 on
    an engine not in :data:`CONCURRENT_ENGINES`."""
    if engine not in CONCURRENT_ENGINES:
        return 1
    return max(1, min(int(asked or 0) or (os.cpu_count() or 1), n_runs))


class _Runs:
    """The runs of one ``scomp sim``: what each needs, its session, its files, its lines."""

    def __init__(self, *, course, runs, fw: Path, args, robot, clk_hz: int, engine: str, keys, waves,
                 course_dir: Path, words: list[int], mif_path: Path, board: str, log) -> None:
        self.course, self.runs, self.fw, self.args, self.robot = course, runs, fw, args, robot
        self.clk_hz, self.engine, self.keys, self.waves = clk_hz, engine, keys, waves
        self.course_dir, self.words, self.mif_path, self.board, self.log = course_dir, words, mif_path, board, log
        self.sessions: dict[int, object] = {}

    def out_dir(self, i: int) -> Path:
        return self.course_dir / self.runs[i].safe_name

    def begin(self, i: int) -> None:
        """The previous run's result goes first (docs/promises.md, "Coherent runs")."""
        (self.out_dir(i) / "result.json").unlink(missing_ok=True)

    def run(self, i: int, position: int | None = None, leave: bool = True) -> dict:
        """Run ``i`` to its end: its result (its files written), its wall time logged."""
        import time

        from tb.cosim.session import CosimSession
        t0 = time.monotonic()
        a = self.args
        session = CosimSession(self.course, self.runs[i], firmware=_label(self.fw), robot_file=self.robot.path,
                               sonar_preset=a.sonar, seed=a.seed, clk_hz=self.clk_hz, out_dir=self.out_dir(i),
                               waves=self.waves, switches=a.switches, key_schedule=self.keys, board=self.board)
        self.sessions[i] = session
        result = _run_one(self.engine, session, self.words, self.mif_path, self.board, position, leave)
        _report_unmapped_io(self.log, result)
        self.log.info(f"{self.runs[i].name}: {result.get('outcome')} ({time.monotonic() - t0:.1f} s wall time); "
                      f"its files: {_shown(self.out_dir(i))}/ (result.json, trajectory.csv, path.png, board.log, "
                      f"replay.html{', waves.gtkw' if self.waves else ''})")
        return result

    def abort(self, i: int) -> None:
        _aborted(self.sessions.get(i), self.out_dir(i), self.course, self.runs[i], self.fw, self.args, self.engine)

    def emit(self, result: dict) -> None:
        """A finished run's ``--json`` line (the caller keeps the course's order)."""
        if self.args.json:
            from scomp.util.fileio import json_text
            print(json_text(result), flush=True)


def _one_by_one(r: _Runs) -> list[dict]:
    """The runs one after the other, in this thread (``--jobs 1``, the ISS)."""
    from scomp.util.signals import Terminated
    results = []
    for i in range(len(r.runs)):
        r.begin(i)
        try:
            result = r.run(i)
        except (KeyboardInterrupt, Terminated):
            r.abort(i)
            raise
        results.append(result)
        r.emit(result)
    return results


def _at_once(r: _Runs, jobs: int) -> list[dict]:
    """The runs ``jobs`` at a time, each in a thread of its own (its simulator is a process,
    its plant the thread's Python); results, ``--json`` lines and the table in the course's
    order. The engine's build is made here first, once (tb/tools/engines.py ``prepare``).

    This (the main) thread gets SIGINT/SIGTERM and a run's error: it then stops the other
    runs (ends every simulator below this process until their threads have ended, at most
    :data:`STOP_WAIT_S`), gives each run it stopped (interrupted: each that began) and that
    has no result its aborted result.json, and raises the interruption or the first error
    (its run: no result, as when run alone)."""
    import collections
    import queue
    import threading
    import time

    from scomp.util.signals import Terminated, become_subreaper, end_descendants
    from tb.tools import engines

    n = len(r.runs)
    todo = collections.deque(range(n))
    begun: set[int] = set()        # their old result.json removed
    taken: set[int] = set()        # started by a worker
    lock = threading.Lock()
    stop = threading.Event()
    done: queue.Queue = queue.Queue()
    results: dict[int, dict] = {}
    failed: int | None = None

    def take() -> int | None:
        with lock:
            if stop.is_set() or not todo:
                return None
            i = todo.popleft()
            begun.add(i)
            taken.add(i)
        r.begin(i)
        return i

    def worker(slot: int) -> None:
        while (i := take()) is not None:
            try:
                done.put((i, r.run(i, position=slot, leave=False), None))
            except BaseException as e:        # judged by the main thread
                done.put((i, None, e))
                return

    def collect(block: bool) -> tuple[int, dict | None, BaseException | None] | None:
        try:
            return done.get(timeout=0.5) if block else done.get_nowait()
        except queue.Empty:
            return None

    for i in range(min(jobs, n)):             # the first runs have begun: their old results go now
        begun.add(i)
        r.begin(i)
    threads = [threading.Thread(target=worker, args=(slot,), name=f"scomp sim {slot}", daemon=True)
               for slot in range(jobs)]
    try:
        become_subreaper()                    # each simulator's own children stay ours (end_descendants)
        try:
            engines.get(r.engine).prepare(r.board)
        except BaseException:                 # SIGINT/SIGTERM during the build: no compiler left running
            end_descendants(1.0)
            raise
        for t in threads:
            t.start()
        emitted = 0
        while emitted < n:
            got = collect(block=True)
            if got is None:
                if not any(t.is_alive() for t in threads) and done.empty():
                    raise RuntimeError("scomp sim: the runs' threads ended without their results")
                continue
            i, result, err = got
            if err is not None or result is None:
                failed = i
                raise err or RuntimeError(f"scomp sim: run {i} ended without a result")
            results[i] = result
            while emitted in results:
                r.emit(results[emitted])
                emitted += 1
    except BaseException as first:
        cause: BaseException = first
        stop.set()
        deadline = time.monotonic() + STOP_WAIT_S
        while any(t.is_alive() for t in threads) and time.monotonic() < deadline:
            try:                              # a Ctrl-C meanwhile: the stop goes on
                end_descendants(1.0)
                for t in threads:
                    t.join(0.2)
            except (KeyboardInterrupt, Terminated) as e:
                if not isinstance(cause, (KeyboardInterrupt, Terminated)):
                    cause, failed = e, None   # a Ctrl-C (which ends the simulators too) after a run's error
        while (got := collect(block=False)) is not None:
            if got[1] is not None:            # ended (its result written) before the stop reached it
                results[got[0]] = got[1]
        # interrupted: every run that began (the build counts: as for a run alone, docs/promises.md);
        # an error (a run's, or the build's): the runs it stopped
        stopped = begun if isinstance(cause, (KeyboardInterrupt, Terminated)) else taken
        for i in sorted(stopped - set(results) - {failed}):
            for _ in range(3):
                try:
                    r.abort(i)
                    break
                except (KeyboardInterrupt, Terminated) as e:
                    if not isinstance(cause, (KeyboardInterrupt, Terminated)):
                        cause = e
        if cause is first:
            raise
        raise cause from None
    return [results[i] for i in range(n)]


def cli_sim(args) -> int:
    from robot_model.config import load_robot
    from robot_model.course import load_course
    from tb.cosim.board_io import parse_keys

    robot = load_robot(args.robot)
    robot.preset(args.sonar)                            # an unknown preset fails now
    course = load_course(args.course, robot)
    runs = [course.run(args.run_name)] if getattr(args, "run_name", None) else list(course.runs)
    fw = _firmware_path(args.firmware)
    out_root = Path(args.out or DEFAULT_OUT)
    clk_hz = args.clk_hz if args.clk_hz is not None else DEFAULT_CLK_HZ
    check_clk_hz(clk_hz, "--clk-hz")
    if isinstance(args.switches, int) and not 0 <= args.switches <= 0x3FFFF:
        raise UserError(f"--switches {args.switches:#x}: must be 0..0x3FFFF (SW17..SW0)")
    engine = getattr(args, "engine", None) or "rtl"
    keys = parse_keys(args.keys) if getattr(args, "keys", None) else None
    # docs/promises.md: each run folder is this run's alone (a lock, taken for
    # every run before anything is written), and never shows an old result
    from contextlib import ExitStack

    from scomp.util.fileio import FolderLock, ensure_folder
    from tb.tools.progress import get_logger
    log = get_logger("sim")
    waves = getattr(args, "waves", None) or None
    asked = getattr(args, "jobs", 0) or 0
    jobs = sim_jobs(asked, engine, len(runs))
    if asked > 1 and engine not in CONCURRENT_ENGINES:
        log.info(f"scomp sim --jobs {asked}: the {engine} engine runs in this process, one run at a time")
    ensure_folder(out_root, "--out folder")
    course_dir = course_folder(out_root, course, fw)
    with ExitStack() as locks:
        for run in runs:
            locks.enter_context(FolderLock(course_dir / run.safe_name))
        words, mif_path = load_firmware(fw, course_dir, board=getattr(args, "board", None))
        board = getattr(args, "board", None) or firmware_board(mif_path) or DEFAULT_BOARD
        runner = _Runs(course=course, runs=runs, fw=fw, args=args, robot=robot, clk_hz=clk_hz, engine=engine,
                  keys=keys, waves=waves, course_dir=course_dir, words=words, mif_path=mif_path, board=board,
                  log=log)
        if jobs > 1:
            log.info(f"scomp sim: {len(runs)} runs, {jobs} at a time")
        results = _at_once(runner, jobs) if jobs > 1 else _one_by_one(runner)
    text = format_table(results)
    seed = format_seed_comparison(results)
    if seed:
        text += "\n" + seed
    print(text, end="", file=sys.stderr if args.json else sys.stdout)
    unfinished = [r for r in results if r.get("outcome") != "finished"]
    if getattr(args, "strict", False) and unfinished:
        which = ", ".join(f"{r.get('run')}: {r.get('outcome')}" for r in unfinished)
        log.warning(f"scomp sim --strict: {len(unfinished)} of {len(results)} runs did not finish "
                    f"({which}): exit 1")
        return 1
    return 0


def _shown(p: Path) -> str:
    return os.path.relpath(p) if not p.is_absolute() or p.is_relative_to(Path.cwd()) else str(p)


def _report_unmapped_io(log, result: dict) -> None:
    """One console line when the firmware did IN/OUT at addresses with no device
    (result.json ``unmapped_io``; each access is a line in board.log)."""
    u = result.get("unmapped_io")
    if not u or not u.get("count"):
        return
    first = u.get("first") or {}
    log.warning(f"{result.get('run')}: {u['count']} IN/OUT to IO addresses with no device on the "
                f"{result.get('board')} board ({', '.join(u.get('addresses', []))}); the first: "
                f"{first.get('op')} at PC &H{first.get('pc', 0):03X}, sim t {first.get('t_s', 0):.3f} s "
                f"(each distinct one in board.log; docs/io-map.md)")
