"""The engine-independent co-simulation session (no cocotb here).

An engine (the ISS in :mod:`tb.cosim.iss_engine`, the RTL under GHDL/cocotb in
``tb.cosim.rtl_engine``) drives one run of one course like this::

    session = CosimSession(course, run, firmware="firmware/wallfollow.asm", out_dir=...)
    while True:
        inp = session.inputs()              # put these on the board's input ports
        ...run the board for session.step_s (session.step_cycles clocks)...
        view = board_view() if session.wants_view() else None
        if not session.advance(BoardOutputs(lvelcmd, rvelcmd, lpwm, rpwm, lvel, rvel, sonaren,
                                            sonar_sel, sonar_phase, sonar_active, sonar_pings, view)):
            break
    result = session.finish(cycles=total_cycles, wall_s=elapsed, engine="iss")

Timing: step ``n`` covers ``[t, t + step_s)``.  :meth:`inputs` gives the
plant's registers at ``t`` and the keys and switches in force at ``t``.
:meth:`advance` takes the board's outputs observed at the END of that step and
moves the plant over the same interval with the motor drives (the FPGA's PWM)
observed at the end of the PREVIOUS step (0 at first: the reset values): a
zero-order hold sampled at ``t``, so the plant never acts on a drive before
the board has set it.  The latency is one plant step (5 ms); the drives
change only at the 10 Hz edges, so this is the step-end sample, not an
average over the step.

Sound: when the outputs show a new ping (``sonar_pings`` changed, a ping
active) whose INIT (tick 101 of the ping) is still ahead, the session works
out the clock edge of that INIT from the ping's phase and the time base
(``DIVIDER_PHASE``), traces the ping at the last step boundary at least one
10 kHz tick before it and puts the echo delay on ``echo_ticks[sel]`` in the
inputs of the step that starts there.  With steps of at most 5 ms that
boundary is always at least two steps after the outputs that showed the ping,
so an engine that runs the plant one step ahead (tb.cosim.rtl_engine) traces the
same ping at the same pose as one that does not.

For an engine in another process (cocotb inside GHDL), :attr:`spec` is a
JSON-able dict of the constructor's arguments and :meth:`from_spec` rebuilds
an identical session from it.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from robot_model.amigobot import AmigoBot, Pose
from robot_model.config import load_robot
from robot_model.course import Course, Run, load_course
from robot_model.scoring import Scorer
from robot_model.sonar import NO_ECHO, board_mm
from scomp.errors import UserError
from tb.cosim.outputs import (atomic_write, plot_path, write_board_log, write_trajectory)

VIEW_EVERY_S = 0.020          # sample the display every 20 ms
TRAJ_EVERY_S = 0.020          # one trajectory row every 20 ms (and the last step)
KEYS_RELEASED = 0b1111


@dataclass
class BoardInputs:
    """What the plant and the operator put on the board now (docs/contract-2011.md)."""
    lcount: int               # 32-bit raw encoder counts: the left counts up going forward
    rcount: int               # the right counts DOWN going forward
    echo_ticks: list[int]     # 8 x: transducer i's next echo, 10 kHz ticks after its INIT (0xFFFF = none)
    keys: int                 # KEY3..KEY0 bits, active low (0b1111 = none pressed); KEY0 low = reset
    switches: int             # SW17..SW0
    di: int = 0               # the robot's digital inputs, 11 bits (XIO bits 13..3)


@dataclass
class BoardOutputs:
    """What the board drives, read by the engine at the end of a step."""
    lvelcmd: int              # the raw latched 16-bit words (only the low byte counts)
    rvelcmd: int
    lpwm: int                 # signed drive -4095..4095 (duty = |drive| / 4096)
    rpwm: int
    lvel: int                 # the LVEL/RVEL registers (signed 16-bit, velocity units)
    rvel: int
    sonaren: int              # 8-bit mask
    sonar_sel: int            # the transducer of the current ping
    sonar_phase: int          # tick within the current ping, 0..501
    sonar_active: bool        # a ping is in progress
    sonar_pings: int          # pings started (16 bits, wraps)
    view: dict | None = None  # {"lcd": [l1, l2], "hex": "HEX7..HEX0", "seg": [...], "ledr": int, "ledg": int}


#: the outputs of a board just out of reset
RESET_OUTPUTS = BoardOutputs(0, 0, 0, 0, 0, 0, 0, 0, 0, False, 0)

PING_INIT_TICK = 101          # amigobot.md: a ping fires its transducer at tick 101


def velcmd_units(word: int) -> int:
    """The command a LVELCMD/RVELCMD word means: its low byte, signed; 0x80 = 0."""
    b = int(word) & 0xFF
    if b == 0x80:
        return 0
    return b - 0x100 if b & 0x80 else b


def divider_phase(seed: int, clk_hz: int) -> int:
    """The time base's power-on phase for a run (one function for every engine)."""
    from scomp import devices
    return int(devices.divider_phase(seed, clk_hz))


@dataclass(frozen=True)
class KeyPress:
    """KEY ``key`` (0..3) held down from ``at_s`` for ``hold_s`` seconds."""
    key: int
    at_s: float
    hold_s: float = 0.2


# The seed's start-up: "KEY3 is then pressed to initialize the robot. Lastly,
# KEY2 is pressed to start the program."
DEFAULT_KEYS = (KeyPress(3, 0.5, 0.2), KeyPress(2, 1.0, 0.2))


def _s16(v: int) -> int:
    v = int(v) & 0xFFFF
    return v - 0x10000 if v & 0x8000 else v


def parse_keys(text: str) -> tuple[KeyPress, ...]:
    """``"KEY3@0.5:0.2,KEY2@1.0"``: KEY k pressed at AT seconds, held HOLD (default 0.2) s."""
    out = []
    for item in filter(None, (t.strip() for t in text.split(","))):
        try:
            name, rest = item.split("@", 1)
            at, _, hold = rest.partition(":")
            key = int(name.strip().upper().removeprefix("KEY"))
            out.append(KeyPress(key, float(at), float(hold) if hold else 0.2))
        except ValueError:
            raise UserError(f"--keys: {item!r} is not KEYk@AT[:HOLD] (e.g. KEY3@0.5:0.2)") from None
    if not out:
        raise UserError("--keys: no key press given (e.g. KEY3@0.5,KEY2@1.0)")
    return _keys(out)


def _keys(schedule: Any) -> tuple[KeyPress, ...]:
    if schedule is None:
        return DEFAULT_KEYS
    out = []
    for k in schedule:
        if isinstance(k, KeyPress):
            out.append(k)
        elif isinstance(k, dict):
            out.append(KeyPress(int(k["key"]), float(k["at_s"]), float(k.get("hold_s", 0.2))))
        else:
            key, at, *hold = k
            out.append(KeyPress(int(key), float(at), float(hold[0]) if hold else 0.2))
    for k in out:
        if (not 0 <= k.key <= 3 or not (math.isfinite(k.at_s) and math.isfinite(k.hold_s))
                or k.at_s < 0 or k.hold_s <= 0):
            raise UserError(f"key schedule: bad key press {k} (key 0..3, finite at_s >= 0, hold_s > 0)")
    return tuple(out)


def run_dir(out_root: Path, course: Course, run: Run) -> Path:
    """``<out_root>/<course>/<run>/``, both names made file-system-safe."""
    return Path(out_root) / course.safe_name / run.safe_name


class CosimSession:
    """One run of one course: the plant, the operator's keys, scoring and outputs."""

    def __init__(self, course: Course | str | Path, run: Run | str | None = None, *,
                 firmware: str, robot_file: str | Path | None = None,
                 sonar_preset: str | None = None, seed: int = 1, clk_hz: int = 100_000,
                 out_dir: str | Path, waves: bool = False,
                 key_schedule: Sequence[Any] | None = None, progress: bool | None = None,
                 switches: int | None = None, di: int | None = None,
                 board: str | None = None) -> None:
        """``progress``: None = a progress line when stderr is a terminal,
        True = always (forced), False = never.  ``switches`` and ``di`` override the
        run's.  ``board``: the board profile the engine builds (recorded in the result)."""
        self.t_wall0 = time.time()
        self._perf0 = time.perf_counter()
        self.robot = load_robot(robot_file)
        self.course = course if isinstance(course, Course) else load_course(course, self.robot)
        if run is None:
            run = self.course.runs[0]
        self.run = run if isinstance(run, Run) else self.course.run(run)
        self.preset = self.robot.preset(sonar_preset)
        if isinstance(clk_hz, bool) or not isinstance(clk_hz, int) or clk_hz <= 0 or clk_hz % 10_000:
            raise UserError(f"clock: CLK_HZ must be a positive multiple of 10000 (the time base "
                            f"divides it down to 10 kHz), not {clk_hz!r}")
        self.firmware = str(firmware)
        self.seed = int(seed)
        self.clk_hz = clk_hz
        self.out_dir = Path(out_dir)
        self.waves = bool(waves)
        self.keys = _keys(key_schedule)
        sw = switches if switches is not None else self.run.switches
        self.switches = int(sw or 0) & 0x3FFFF
        d_in = di if di is not None else getattr(self.run, "di", 0)
        self.di = int(d_in or 0) & 0x7FF
        self.board = board
        self.divider_phase = divider_phase(self.seed, clk_hz)
        self.tick_cycles = clk_hz // 10_000          # clocks per 10 kHz tick
        self.spec: dict[str, Any] = {
            "course": str(self.course.path), "run": self.run.name, "firmware": self.firmware,
            "robot_file": str(self.robot.path), "sonar_preset": self.preset.name, "seed": self.seed,
            "clk_hz": clk_hz, "out_dir": str(self.out_dir), "waves": self.waves,
            "key_schedule": [[k.key, k.at_s, k.hold_s] for k in self.keys],
            "progress": progress, "switches": switches, "di": di, "board": board}

        # time: whole clocks per plant step, at most the robot file's step
        self.step_cycles = max(1, math.floor(self.robot.step_s * clk_hz + 1e-9))
        self.step_s = self.step_cycles / clk_hz
        self.step_ns = round(self.step_s * 1e9)
        self.step_index = 0
        self.cycle = 0                               # board clocks simulated so far
        self._view_every = max(1, round(VIEW_EVERY_S / self.step_s))
        self._traj_every = max(1, round(TRAJ_EVERY_S / self.step_s))

        # the plant, seeded: one Generator for every random draw
        self.rng = np.random.default_rng(self.seed)
        st = self.run.start
        self.plant = AmigoBot(self.robot, self.preset, self.course.segments_mm(),
                              Pose(st.x_cm * 10, st.y_cm * 10, math.radians(st.heading_deg)),
                              self.rng)
        if self.plant.collided:                      # the loader checks this; a Course built by hand may not
            raise UserError(f"{self.course.path}: runs[{self.run.index}].start: the robot touches a wall")
        side = self.robot.sonar.transducers[self.run.side_sensor]
        self.scorer = Scorer(self.course, self.run, (side.x_mm / 10, side.y_mm / 10))
        self._drive = (0, 0)                         # the motors' drives held over the coming step
        self._last_out = RESET_OUTPUTS
        self._pings_seen = 0
        self._traces: list[tuple[int, int]] = []     # (step boundary, transducer) still to trace
        self.echo_ticks = [NO_ECHO] * 8              # what the board's echo model is given
        self._echo_mm = [NO_ECHO] * 8                # what each last traced ping reads on the board
        self.late_traces = 0
        self._awaiting_outputs = False               # step_plant() done, take_outputs() not yet
        self.ended = False
        self.finished = False

        # records
        self._rows: list[tuple] = []
        self._path: list[tuple[float, float, float]] = []   # x, y, error (nan if not sampled)
        self._views: list[tuple[float, dict]] = []
        self._last_view: dict | None = None
        self._keys_now = KEYS_RELEASED
        self._record(0.0)

        # waves: the VCD is opened at the first step, so a fresh session pickles
        # (tb.cosim.rtl_engine sends it to the simulator process that way)
        self.vcd = None

        # progress (decided here, in the parent process of any engine)
        self.progress = bool(_isatty(sys.stderr) if progress is None else progress)
        self._progress_tty = _isatty(sys.stderr)
        self._progress_next = 0.0
        self._progress_shown = False
        self._started = False

    @classmethod
    def from_spec(cls, spec: dict[str, Any]) -> "CosimSession":
        s = dict(spec)
        return cls(s.pop("course"), s.pop("run"), **s)

    # ------------------------------------------------------------ engine API
    @property
    def time_limit_s(self) -> float:
        """The run's time limit (simulated seconds)."""
        return self.run.time_limit_s

    def __getstate__(self) -> dict:
        if self.vcd is not None:
            raise RuntimeError("a CosimSession can be pickled only before its first step")
        return self.__dict__.copy()

    def _start(self) -> None:
        self._started = True
        self._perf0 = time.perf_counter()
        self._progress_next = self._perf0 + (0.25 if self._progress_tty else 5.0)
        if self.waves:
            from tb.cosim.waves import PlantVcd
            self.vcd = PlantVcd(self.out_dir / "plant.vcd", _VCD_SIGNALS,
                                comment=f"{self.course.name} / {self.run.name}, seed {self.seed}")
            self._vcd_sample()

    @property
    def t_s(self) -> float:
        """Simulated time at the start of the coming step."""
        return self.step_index * self.step_s

    def key_bits(self, t: float) -> int:
        bits = KEYS_RELEASED
        for k in self.keys:
            if k.at_s <= t + 1e-12 < k.at_s + k.hold_s:
                bits &= ~(1 << k.key)
        return bits

    def inputs(self) -> BoardInputs:
        """The values to apply for the coming step."""
        inp = self.peek_inputs()
        self.inputs_applied(inp)
        return inp

    def peek_inputs(self) -> BoardInputs:
        """:meth:`inputs` without taking them as applied yet: for an engine that
        works a step ahead (it calls :meth:`inputs_applied` when they are)."""
        p = self.plant
        return BoardInputs(lcount=p.lcount, rcount=p.rcount, echo_ticks=list(self.echo_ticks),
                           keys=self.key_bits(self.t_s), switches=self.switches, di=self.di)

    def inputs_applied(self, inp: BoardInputs) -> None:
        """``inp`` (from :meth:`peek_inputs`) is on the board for the coming step."""
        self._keys_now = inp.keys

    def wants_view(self) -> bool:
        """Whether the engine should sample the display at the end of this step."""
        return self.step_index % self._view_every == 0

    def advance(self, out: BoardOutputs) -> bool:
        """Consume the outputs observed at the end of the step, step the plant
        over it, record and score.  False once the run has ended.

        The same as :meth:`step_plant` then :meth:`take_outputs`."""
        self.step_plant()
        return self.take_outputs(out)

    def step_plant(self) -> bool:
        """The first half of :meth:`advance`: move the plant over the coming step
        with the commands held (those observed at the end of the previous step)
        and score it; False when the run ends with this step.  It needs nothing
        the board does during the step, so an engine may run it while the board
        simulates the step (:mod:`tb.cosim.rtl_engine` does), and then must call
        :meth:`take_outputs` with the step's outputs before the next one."""
        if self.ended:
            raise RuntimeError("advance() after the run has ended")
        if self._awaiting_outputs:
            raise RuntimeError("step_plant() twice without take_outputs()")
        if not self._started:
            self._start()
        t0 = self.t_s
        p = self.plant
        p.step(self.step_ns, self._drive[0], self._drive[1])
        self.step_index += 1
        self.cycle += self.step_cycles
        if self._traces:
            self._trace_due()
        t1 = self.t_s
        pose = p.pose
        outcome = self.scorer.update(t0, t1, pose.x_mm / 10, pose.y_mm / 10, pose.theta,
                                     p.moving, p.collided)
        self.ended = outcome is not None
        self._awaiting_outputs = True
        return not self.ended

    def take_outputs(self, out: BoardOutputs) -> bool:
        """The second half of :meth:`advance`: the board's outputs observed at the
        end of the step :meth:`step_plant` moved over (held over the next step);
        record.  False once the run has ended."""
        if not self._awaiting_outputs:
            raise RuntimeError("take_outputs() without step_plant()")
        self._awaiting_outputs = False
        t1 = self.t_s
        self._drive = (_drive(out.lpwm), _drive(out.rpwm))
        pings = int(out.sonar_pings) & 0xFFFF
        if pings != self._pings_seen:
            self._pings_seen = pings
            if out.sonar_active and int(out.sonar_phase) < PING_INIT_TICK:
                self._schedule_trace(int(out.sonar_sel) & 7, int(out.sonar_phase))
        self._last_out = out
        if out.view is not None:
            v = _norm_view(out.view)
            if v != self._last_view:
                self._views.append((t1, v))
                self._last_view = v
        if self.ended or self.step_index % self._traj_every == 0:
            self._record(t1)
        if self.vcd is not None:
            self._vcd_sample()
        if self.progress and time.perf_counter() >= self._progress_next:
            self._show_progress()
        return not self.ended

    def _schedule_trace(self, sel: int, phase: int) -> None:
        """A new ping of ``sel`` seen at phase ``phase`` at the end of the step just
        taken (board clock ``self.cycle``): when its INIT comes, and where to trace."""
        tk = self.tick_cycles
        e = self.cycle                                   # the first clock edge after these outputs
        e_tick = e + (-(e + self.divider_phase)) % tk    # the next 10 kHz tick edge
        e_init = e_tick + (PING_INIT_TICK - phase - 1) * tk
        # the last step boundary at least one tick before INIT: inputs applied at a
        # boundary k x step_cycles are seen from the edge with that index on
        k = (e_init - tk) // self.step_cycles
        if k < self.step_index:                          # cannot happen with steps of <= 5 ms
            k = self.step_index
            self.late_traces += 1
        self._traces.append((k, sel))
        if k == self.step_index:
            self._trace_due()

    def _trace_due(self) -> None:
        """Trace every ping whose boundary is now (the plant is at it)."""
        k = self.step_index
        keep = []
        for when, sel in self._traces:
            if when <= k:
                d = self.plant.ping(sel)
                self.echo_ticks[sel] = d
                self._echo_mm[sel] = board_mm(d)
            else:
                keep.append((when, sel))
        self._traces = keep

    def abort(self, engine: str) -> dict:
        """An interrupted run (SIGINT/SIGTERM, docs/promises.md): result.json
        with ``"outcome": "aborted"``, scored as far as it got, and the
        trajectory and board log of the part it ran (no picture: quick).
        Once only: a second call returns the first's result."""
        done = getattr(self, "result", None)
        if isinstance(done, dict) and done.get("outcome") == "aborted":
            return done
        return self.finish(cycles=self.cycle, wall_s=max(time.time() - self.t_wall0, 0.0), engine=engine,
                           aborted=True)

    def finish(self, *, cycles: int, wall_s: float, engine: str, extra: dict | None = None,
               aborted: bool = False) -> dict:
        """Write the run's files and return its result (the result.json dict).
        ``extra``: engine-specific figures added to the result (e.g. instructions).
        ``aborted``: the run was interrupted (see :meth:`abort`)."""
        if not self.ended:
            self.scorer.abort(self.t_s)
            self.ended = True
            self._record(self.t_s)
        if self.progress:
            self._show_progress(final=True)
        sc = self.scorer
        summ = sc.summary()
        pose = self.plant.pose
        sim_s = self.t_s
        result = {
            "course": self.course.name, "run": self.run.name, "side": self.run.side,
            "firmware": self.firmware,
            "outcome": summ["outcome"], "time_s": summ["time_s"],
            "completeness_pct": summ["completeness_pct"], "accuracy_pct": summ["accuracy_pct"],
            "collisions": summ["collisions"], "seed": self.seed, "clk_hz": self.clk_hz,
            "cycles": int(cycles), "wall_s": round(float(wall_s), 3),
            "sections": summ["sections"],
            # extras
            "engine": engine, "sim_time_s": round(sim_s, 3),
            "rtf": round(sim_s / wall_s, 3) if wall_s > 0 else None,
            "sonar": self.preset.name, "robot": str(self.robot.path),
            "switches": f"0x{self.switches:05X}" if self.switches > 0xFFFF else f"0x{self.switches:04X}",
            "step_s": self.step_s,
            "steps": self.step_index, "pings": self.plant.pings,
            "board": self.board, "di": f"0x{self.di:03X}", "divider_phase": self.divider_phase,
            "units": {"velocity": "board units: 640 encoder counts/s (5.155 mm/s)",
                      "distance_board": "mm (DISTi = 17 x raw - 50)",
                      "scoring": "cm, s (cosim.md)"},
            "start_time_s": None if sc.t_first_motion is None else round(sc.t_first_motion, 3),
            "end": {"t_s": round(sc.t_end, 3), "x_cm": round(pose.x_mm / 10, 2),
                    "y_cm": round(pose.y_mm / 10, 2), "heading_deg": round(pose.heading_deg, 2),
                    "sections_completed": sc.current,
                    "walls_touched": sorted({self.course.walls[int(self.course.segment_wall[j])].label
                                             for j in self.plant.hit_walls}) if self.plant.collided else []},
        }
        if extra:
            result.update({k: v for k, v in extra.items() if k not in result})
        if aborted:
            result["outcome"] = "aborted"
        self.result = result
        d = self.out_dir
        d.mkdir(parents=True, exist_ok=True)
        from scomp.fileio import json_text
        write_trajectory(d / "trajectory.csv", self._rows)
        write_board_log(d / "board.log", self._views,
                        f"# {self.course.name} / {self.run.name}: what the board showed, each time it "
                        f"changed (sampled every {self._view_every * self.step_s * 1000:g} ms)")
        if aborted:
            atomic_write(d / "result.json", json_text(result, indent=1) + "\n")
            return result
        self._plot(d / "path.png")
        if self.vcd is not None:
            self.vcd.close(self.step_index * self.step_ns)
            from tb.cosim.waves import finalize_waves
            # under GHDL the RTL's rtl.vcd is still being written: the caller
            # merges it after the simulator has exited (finalize_waves again)
            finalize_waves(d, since=self.t_wall0, merge_rtl=(engine != "rtl"))
        atomic_write(d / "result.json", json_text(result, indent=1) + "\n")
        from tb.cosim.replay import try_write_replay
        try_write_replay(d, self.course.path)        # replay.html beside the results (never raises)
        return result

    # ------------------------------------------------------------ internals
    def _record(self, t: float) -> None:
        p = self.plant
        pose = p.pose
        o = self._last_out
        mask = int(o.sonaren) & 0xFF
        dist = [d if mask >> i & 1 else NO_ECHO for i, d in enumerate(self._echo_mm)]
        s = self.scorer.last
        side = s.distance_cm if s is not None else math.nan
        err = (s.distance_cm - self.run.wall_distance_cm) if (s is not None and s.in_window) else math.nan
        self._rows.append((round(t, 6), pose.x_mm / 10, pose.y_mm / 10, pose.heading_deg,
                           p.vl_units, p.vr_units, *dist,
                           velcmd_units(o.lvelcmd), velcmd_units(o.rvelcmd), _s16(o.lvel), _s16(o.rvel),
                           self._drive[0], self._drive[1], mask, p.lcount, p.rcount,
                           self._keys_now, min(self.scorer.current, self.scorer.n_sections), side))
        self._path.append((pose.x_mm / 10, pose.y_mm / 10, err))

    def _vcd_sample(self) -> None:
        p = self.plant
        pose = p.pose
        s = self.scorer.last
        o = self._last_out
        self.vcd.sample(self.step_index * self.step_ns,
                        [pose.x_mm / 10, pose.y_mm / 10, pose.heading_deg, p.vl_units, p.vr_units,
                         *(float(d) for d in self._echo_mm), float(velcmd_units(o.lvelcmd)),
                         float(velcmd_units(o.rvelcmd)), float(self._drive[0]), float(self._drive[1]),
                         int(o.sonaren) & 0xFF, float(self.scorer.current),
                         s.distance_cm if s is not None else 0.0])

    def _show_progress(self, final: bool = False) -> None:
        el = time.perf_counter() - self._perf0
        t = self.t_s
        sc = self.scorer
        line = (f"[{self.course.name} / {self.run.name}] t = {t:7.1f} s  section "
                f"{min(sc.current + 1, sc.n_sections)}/{sc.n_sections}"
                f"{' done' if sc.current >= sc.n_sections else ''}  "
                f"{t / el if el > 0 else 0:6.1f}x real time")
        if final and sc.outcome:
            line += f"  {sc.outcome}"
        if self._progress_tty:
            sys.stderr.write("\r" + line + ("\n" if final else "\x1b[K"))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()
        self._progress_shown = True
        self._progress_next = time.perf_counter() + (0.25 if self._progress_tty else 5.0)

    def _plot(self, path: Path) -> None:
        from robot_model.geometry import transform
        sc = self.scorer
        pts = np.array(self._path, dtype=float)
        out_cm = np.asarray(self.robot.body.outline_mm()) / 10
        pose = self.plant.pose
        st = self.run.start
        why = {"finished": "finished", "collision": "collision", "timeout": "time limit",
               "stalled": "stalled (no progress for 30 s)", "aborted": "stopped by the engine"}
        end_text = f"{why.get(sc.outcome, sc.outcome)} at {sc.t_end:.1f} s"
        summ = sc.summary()
        plot_path(path, segs_cm=self.course.segments_cm(),
                  followed=self.course.walls[self.run.follow].points_cm,
                  xs=pts[:, 0], ys=pts[:, 1], errs=pts[:, 2], tolerance_cm=self.run.tolerance_cm,
                  sections=summ["sections"], cross_dirs=sc.cross_dir,
                  end_pose=(pose.x_mm / 10, pose.y_mm / 10, pose.theta),
                  body_cm=transform(out_cm, pose.x_mm / 10, pose.y_mm / 10, pose.theta),
                  start_body_cm=transform(out_cm, st.x_cm, st.y_cm, math.radians(st.heading_deg)),
                  title=(f"{self.course.name} / {self.run.name} ({self.run.side} wall): "
                         f"{summ['outcome']}, completeness {summ['completeness_pct']:.0f} %, "
                         f"accuracy {summ['accuracy_pct']:.0f} %, time {summ['time_s']:.1f} s\n"
                         f"{self.firmware}, seed {self.seed}, sonar {self.preset.name}"),
                  end_text=end_text)


_VCD_SIGNALS = ([("x_cm", "real", 64), ("y_cm", "real", 64), ("heading_deg", "real", 64),
                 ("vl_640cps", "real", 64), ("vr_640cps", "real", 64)]
                + [(f"dist{i}_mm", "real", 64) for i in range(8)]
                + [("lvelcmd_u", "real", 64), ("rvelcmd_u", "real", 64),
                   ("lpwm_drive", "real", 64), ("rpwm_drive", "real", 64), ("sonaren", "wire", 8),
                   ("section", "real", 64), ("side_cm", "real", 64)])


def _drive(v: int) -> int:
    """A signed drive, clamped to what the FPGA can put out."""
    v = int(v)
    return max(-4095, min(4095, v))


def _norm_view(v: dict) -> dict:
    lcd = v.get("lcd") or ["", ""]
    out = {"lcd": [str(x) for x in lcd], "hex": str(v.get("hex", "")),
           "ledr": int(v.get("ledr", 0)), "ledg": int(v.get("ledg", 0))}
    if "seg" in v:
        out["seg"] = [int(x) for x in v["seg"]]
    return out


def _isatty(f: Any) -> bool:
    try:
        return bool(f.isatty())
    except (AttributeError, ValueError):
        return False


class ControllerBoard:
    """The FPGA's AmigoBot controllers alone (scomp.robot_ctrl: the sonar controller
    with the echo model, the two wheels' registers and PI loops), stepped a plant
    step at a time on the session's time base, with no SCOMP: a stand-in for the
    board in tests and for trying a control law.  Set ``lvelcmd``, ``rvelcmd``
    (raw words) and ``sonaren``, then :meth:`step` with the step's inputs."""

    def __init__(self, session: CosimSession) -> None:
        from scomp.robot_ctrl import SonarCtrl, Wheels
        self.s = session
        self.wheels = Wheels()
        self.sonar = SonarCtrl()
        self.lvelcmd = self.rvelcmd = 0
        self.sonaren = 0

    def step(self, inp: BoardInputs, view: dict | None = None) -> BoardOutputs:
        s, w, so = self.s, self.wheels, self.sonar
        w.write(0x3, self.lvelcmd & 0xFFFF)
        w.write(0xB, self.rvelcmd & 0xFFFF)
        if (self.sonaren & 0xFF) != so.sonaren:
            so.write(0x12, self.sonaren & 0xFF)
        so.echo_ticks = list(inp.echo_ticks)
        first, last = s.cycle, s.cycle + s.step_cycles - 1       # the step's clock edges
        ph, T, P = s.divider_phase, s.tick_cycles, s.clk_hz // 10
        ticks = (last + ph) // T - (first - 1 + ph) // T
        if ticks:
            so.run_ticks(ticks)
        for _ in range((last + ph) // P - (first - 1 + ph) // P):
            w.rise_10hz(inp.lcount, inp.rcount)
        return BoardOutputs(w.lvelcmd, w.rvelcmd, w.lpwm, w.rpwm, w.lvel & 0xFFFF, w.rvel & 0xFFFF,
                            so.sonaren, so.sel, so.phase, so.active, so.pings, view)


def run_session(session: CosimSession, step_fn) -> dict:
    """Drive a session with a pure-Python stand-in for the board:
    ``step_fn(session, inputs) -> BoardOutputs`` is called once per step.
    For tests and for trying a control law without SCOMP."""
    t0 = time.perf_counter()
    while True:
        out = step_fn(session, session.inputs())
        if not session.advance(out):
            break
    return session.finish(cycles=session.cycle, wall_s=time.perf_counter() - t0, engine="python")
