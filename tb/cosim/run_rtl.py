"""``scomp run --engine rtl``: a bare program on the whole DE2 board model in GHDL.

:func:`run_program` writes the words as ``scomp.mif``, runs ``board_sim``
(SCOMP, every board device, the HD44780 model; the clock generated in VHDL)
through the cocotb module :mod:`tb.cosim.top_run` from reset until the program
halts (a JUMP to its own address, executed once and counted) or reaches
``max_cycles`` (stopped at that instruction boundary, as the ISS stops), and
returns the same dict as the ISS's ``scomp run --json``, plus ``"board"``.

* The design is built once per GHDL back end into ``build/ghdl/<backend>/board``
  (the folder the co-simulation uses too); the program and the clock are
  generics given at run time (``-gMEM_INIT_FILE``, ``-gCLK_HZ``), so a new
  program needs no rebuild. A stamp file skips even GHDL's own up-to-date check.
* GHDL's output goes to ``ghdl.log`` in the run's folder under ``build/run/``;
  the folder is removed after a good run and kept, named in the error, after a
  failed one.
* ``waves="file.vcd"`` dumps a VCD of the signals in :data:`WAVE_SIGNALS`.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

from scomp import ROOT
from scomp.errors import UserError
from tb.simulators import ghdl

BOARD_TOP = "board_sim"
BOARD_BUILD = "board"
RUN_DIR = ROOT / "build" / "run"
MEM_WORDS = 1024
#: GHDL's time is a 64-bit count of fs: about 9223 s can be simulated
MAX_SIM_S = 9000.0

#: signals in the VCD of ``waves`` (GHDL --read-wave-opt syntax)
WAVE_SIGNALS = """\
$ version 1.1
/board_sim/clk
/board_sim/key_i
/board_sim/sw_i
/board_sim/rstn_o
/board_sim/pc_o
/board_sim/ac_o
/board_sim/ir_o
/board_sim/fetch_o
/board_sim/halt_o
/board_sim/board/io_addr
/board_sim/board/io_data_out
/board_sim/board/io_data_in
/board_sim/board/live_bus
/board_sim/board/io_cycle
/board_sim/board/io_write
/board_sim/ledr_o
/board_sim/ledg_o
/board_sim/hex0_o
/board_sim/hex1_o
/board_sim/hex2_o
/board_sim/hex3_o
/board_sim/hex4_o
/board_sim/hex5_o
/board_sim/hex6_o
/board_sim/hex7_o
/board_sim/lcd_on_o
/board_sim/lcd_rs_o
/board_sim/lcd_en_o
/board_sim/lcd_data_o
/board_sim/lvelcmd_o
/board_sim/rvelcmd_o
/board_sim/sonaren_o
/board_sim/lcd_line1_o
/board_sim/cycles_o
/board_sim/instructions_o
"""


#: the board profiles (de2_top's BOARD_PROFILE generic)
PROFILES = {"course": 0, "seed": 1, "seed-fixed": 2}


def board_sources() -> list[Path]:
    """Every synthesizable file plus the simulation wrapper, the LCD and the echo models."""
    srcs = sorted(ghdl.RTL.glob("*.vhd"))
    srcs += ghdl.rtl("tb/board_sim.vhd", "tb/hd44780_model.vhd", "tb/echo_model.vhd")
    return srcs


def profile_number(board: str | int) -> int:
    """BOARD_PROFILE for a profile name (course, seed, seed-fixed) or number (0, 1, 2)."""
    if isinstance(board, int) and board in PROFILES.values():
        return board
    if isinstance(board, str) and board in PROFILES:
        return PROFILES[board]
    raise UserError(f"--board {board}: must be one of {', '.join(PROFILES)}")


def _sources_digest(sources: list[Path]) -> str:
    h = hashlib.sha256()
    for s in sources:
        st = s.stat()
        h.update(f"{s}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())
    return h.hexdigest()


def build_board() -> Path:
    """Build board_sim unless the stamp says these very sources were built; return the folder."""
    sources = board_sources()
    digest = _sources_digest(sources)
    folder = ghdl.build_dir(BOARD_BUILD)
    stamp = folder / ".run_rtl.stamp"
    if stamp.exists() and stamp.read_text() == digest and any(folder.glob("*.cf")):
        return folder
    folder = ghdl.build(BOARD_BUILD, BOARD_TOP, sources, quiet=True)
    stamp.write_text(digest)
    return folder


def _validate(words: list[int], max_cycles: int, clk_hz: int, switches: int, phase: int) -> list[int]:
    if len(words) > MEM_WORDS:
        raise UserError(f"the program has {len(words)} words; SCOMP's memory holds {MEM_WORDS}")
    if not 0 <= max_cycles < 2**32:
        raise UserError(f"--max-cycles {max_cycles}: the RTL engine counts 0 .. 2^32-1 cycles")
    if clk_hz <= 0 or clk_hz % 10_000 or clk_hz > 1_000_000_000:
        raise UserError(f"--clk-hz {clk_hz}: must be a positive multiple of 10000, at most 1 GHz")
    if not 0 <= phase < clk_hz // 10:
        raise UserError(f"divider phase {phase}: must be 0 .. CLK_HZ/10 - 1 = {clk_hz // 10 - 1}")
    if not 0 <= switches <= 0x3FFFF:
        raise UserError(f"--switches {switches:#x}: the DE2 has 18 switches (0..0x3FFFF)")
    return [int(w) & 0xFFFF for w in words] + [0] * (MEM_WORDS - len(words))


def run_program(words: list[int], max_cycles: int, clk_hz: int = 100_000, switches: int = 0,
                waves: str | None = None, *, board: str | int = "seed", phase: int = 0, di: int = 0,
                keep: bool = False) -> dict:
    """Run ``words`` from reset on the RTL board; the ``scomp run --json`` dict with ``"board"``.

    ``board`` is the profile (course, seed, seed-fixed), ``phase`` the 10 Hz/10 kHz
    divider's count at time 0 (``scomp.devices.divider_phase(seed, clk_hz)``), ``di``
    the robot's digital inputs DI10..DI0 (XIO bits 13..3).
    """
    from scomp.mif import write_mif

    profile = profile_number(board)
    image = _validate(words, max_cycles, clk_hz, switches, phase)
    if not 0 <= di < 2**11:
        raise UserError(f"di {di:#x}: the robot has 11 digital inputs (0..0x7FF)")
    build_board()
    RUN_DIR.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="run-", dir=RUN_DIR))
    ok = False
    log = work / "ghdl.log"
    try:
        mif = work / "scomp.mif"
        write_mif(mif, image)
        result_path = work / "result.json"
        cfg = {"result": str(result_path), "clk_hz": clk_hz, "max_cycles": max_cycles,
               "switches": switches, "di": di, "max_sim_s": MAX_SIM_S - 1.0}
        vcd = wave_opt = None
        if waves:
            vcd = Path(waves).resolve()
            if not vcd.parent.is_dir():
                raise UserError(f"--waves {waves}: folder {vcd.parent} does not exist")
            wave_opt = work / "waves.opt"
            wave_opt.write_text(WAVE_SIGNALS)
        # the run, the LCD's settling (<= 1 s simulated) and margin, within GHDL's time range
        stop_s = min((max_cycles + 1000) / clk_hz + 2.0, MAX_SIM_S)
        try:
            ghdl.run(
                BOARD_BUILD, BOARD_TOP, "tb.cosim.top_run",
                parameters={"CLK_HZ": clk_hz, "MEM_INIT_FILE": str(mif),
                            "BOARD_PROFILE": profile, "DIVIDER_PHASE": phase},
                extra_env={"SCOMP_RUN": json.dumps(cfg)},
                stop_time=f"{int(stop_s * 1000) + 1}ms",
                vcd=vcd, wave_opt=wave_opt,
                results_xml=work / "results.xml",
                log_file=log, quiet=True,
            )
        except (RuntimeError, SystemExit, OSError):
            pass   # judged by the result file below
        if not result_path.exists():
            raise UserError(f"the RTL simulation ended without a result; see {log}:\n" + _tail(log))
        res = json.loads(result_path.read_text())
        error = res.pop("error", None)
        if error:
            raise UserError(f"the RTL simulation failed: {error}; see {log}")
        ok = True
        if keep:
            res["run_dir"] = str(work)
        else:
            res.pop("lcd_violations", None)
        return res
    finally:
        if ok and not keep:
            shutil.rmtree(work, ignore_errors=True)


def _tail(log: Path, n: int = 15) -> str:
    if not log.exists():
        return "(no log)"
    return "\n".join(log.read_text(errors="replace").strip().splitlines()[-n:])
