"""``scomp run --engine verilator``: :func:`tb.cosim.run_rtl.run_program` on the Verilator engine.

The same board (rtl/, converted by GHDL: tb/hdl/vl_board_core.vhd) in the Verilog
wrapper tb/hdl/vl_board_sim.v, which has board_sim's ports, driven by the same
cocotb module (:mod:`tb.cosim.top_run`), so the result dict is the same as the GHDL
engine's. Differences from the GHDL engine:

* board_sim's generics CLK_HZ, BOARD_PROFILE and DIVIDER_PHASE are fixed at the
  conversion: one conversion and build per combination, cached in
  ``build/verilator/board_c<CLK_HZ>_p<profile>_d<phase>`` (a few minutes the first
  time on this machine); the firmware is a run-time plus-argument (+mem_hex), so a
  new program needs no rebuild.
* ``waves`` is not supported (use the GHDL engine for waveforms).
"""
from __future__ import annotations

import json
from pathlib import Path

from scomp.errors import UserError
from tb.simulators import ghdl, verilator
from tb.cosim.run_rtl import MEM_WORDS, _validate, profile_number, program_run, stop_s

BOARD_TOP = "board_sim"
#: analysis order for the conversion: the packages first, de2_top's users last
_FIRST = ["scomp_pkg.vhd", "mif_pkg.vhd"]
_LAST = ["hex_disp.vhd", "hex_disp4.vhd", "vel_control.vhd", "robot_io.vhd", "de2_top.vhd"]
#: the Verilog models of what is simulation-only or a black box in the conversion
VERILOG_MODELS = ("scomp_ram.v", "echo_model.v", "hd44780_model.v", "vl_board_sim.v")


def core_sources() -> list[Path]:
    """rtl/ (without scomp_ram.vhd, replaced by its black box) and vl_board_core.vhd, in order."""
    names = sorted(p.name for p in ghdl.RTL.glob("*.vhd"))
    mid = [n for n in names if n not in _FIRST + _LAST + ["scomp_ram.vhd"]]
    return (ghdl.rtl(*_FIRST) + [verilator.TB_HDL / "scomp_ram_bb.vhd"] + ghdl.rtl(*mid)
            + ghdl.rtl(*(n for n in _LAST if n in names)) + [verilator.TB_HDL / "vl_board_core.vhd"])


def board_name(clk_hz: int, profile: int, phase: int) -> str:
    return f"board_c{clk_hz}_p{profile}_d{phase}"


def build_board(clk_hz: int, profile: int = 1, phase: int = 0, kind: str = "cocotb") -> str:
    """Convert and build the board for these generics (cached); the build's name."""
    name = board_name(clk_hz, profile, phase)
    core = verilator.convert(name, "vl_board_core", core_sources(),
                             generics={"CLK_HZ": clk_hz, "BOARD_PROFILE": profile, "DIVIDER_PHASE": phase},
                             blackboxes=["scomp_ram"])
    models = [core, *(verilator.TB_HDL / n for n in VERILOG_MODELS)]
    if kind == "cocotb":
        verilator.build(name, BOARD_TOP, models, kind=kind)
    else:      # bare: board_sim's default inputs, no VPI (the bench)
        verilator.build(name, "board_bare", [*models, verilator.TB_HDL / "vl_board_bare.v"], kind=kind)
    return name


def run_program(words: list[int], max_cycles: int, clk_hz: int = 100_000, switches: int = 0,
                waves: str | None = None, *, board: str | int = "seed", phase: int = 0, di: int = 0) -> dict:
    """Run ``words`` from reset on the Verilator board; the ``scomp run --json`` dict with ``"board"``."""
    if waves:
        raise UserError("--waves: the Verilator engine writes no waveforms; use --engine rtl (GHDL)")
    profile = profile_number(board)
    image = _validate(words, max_cycles, clk_hz, switches, phase, di)
    name = build_board(clk_hz, profile, phase)

    def simulate(work: Path, cfg: dict, log: Path) -> None:
        hex_file = verilator.write_hex(work / "scomp.hex", image[:MEM_WORDS])
        verilator.run(name, BOARD_TOP, "tb.cosim.top_run",
                      plusargs={"clk_hz": clk_hz, "mem_hex": hex_file.resolve(),
                                "stop_ps": int(stop_s(max_cycles, clk_hz) * 1e12) + 1},
                      extra_env={"SCOMP_RUN": json.dumps(cfg)},
                      results_xml=work / "results.xml", log_file=log, quiet=True)

    return program_run("Verilator", "run-vl-", "verilator.log",
                       {"clk_hz": clk_hz, "max_cycles": max_cycles, "switches": switches, "di": di}, simulate)
