"""cocotb side of the co-simulation (runs inside GHDL; pytest never imports it).

The parent process (:mod:`tb.rtl_engine`) pickles a fresh
:class:`tb.cosim_core.CosimSession` and names it in ``$SCOMP_COSIM``. This
coroutine applies the session's board inputs to ``board_sim``'s ports, lets
GHDL run one plant step on its own (the clock is generated in VHDL, so no
Python runs per clock or per bus cycle), reads the board's outputs, and hands
them back to the session, until the session says the run has ended.
"""
from __future__ import annotations

import json
import os
import pickle
import sys
import time
from pathlib import Path

import cocotb
from cocotb.triggers import Timer
from cocotb.utils import get_sim_time

from tb.cosim_core import BoardOutputs

_INPUT_PORTS = ("lpos_i", "rpos_i", "lvel_i", "rvel_i")


class _PortWriter:
    """Writes a port only when its value changes (each write is a VPI call)."""

    def __init__(self, dut) -> None:
        self.dut = dut
        self.last: dict[str, int] = {}

    def put(self, name: str, value: int) -> None:
        if self.last.get(name) != value:
            getattr(self.dut, name).value = value
            self.last[name] = value


def _apply(w: _PortWriter, inp) -> None:
    for i, d in enumerate(inp.dist):
        w.put(f"dist{i}_i", d & 0xFFFF)
    w.put("lpos_i", inp.lpos & 0xFFFFFFFF)
    w.put("rpos_i", inp.rpos & 0xFFFFFFFF)
    w.put("lvel_i", inp.lvel & 0xFFFF)
    w.put("rvel_i", inp.rvel & 0xFFFF)
    w.put("key_i", inp.keys & 0xF)
    w.put("sw_i", inp.switches & 0x3FFFF)


@cocotb.test()
async def cosim(dut):
    try:
        await _cosim(dut)
    finally:
        # end on a Timer, never right after an edge of the VHDL clock, even on
        # failure: otherwise GHDL 2.0 can keep simulating until --stop-time
        await Timer(1, unit="ns")


async def _cosim(dut):
    cfg = json.loads(os.environ["SCOMP_COSIM"])
    with open(cfg["session"], "rb") as fh:
        session = pickle.load(fh)
    if cfg.get("tty"):
        try:
            sys.stderr = open("/dev/tty", "w", buffering=1)
        except OSError:
            pass
    from tb.board_view import read_view

    step_ns = int(session.step_ns)
    writer = _PortWriter(dut)
    wall0 = time.perf_counter()
    _apply(writer, session.inputs())
    lvelcmd, rvelcmd, sonaren = dut.lvelcmd_o, dut.rvelcmd_o, dut.sonaren_o
    while True:
        await Timer(step_ns, unit="ns")
        out = BoardOutputs(
            lvelcmd=lvelcmd.value.to_signed(),
            rvelcmd=rvelcmd.value.to_signed(),
            sonaren=sonaren.value.to_unsigned(),
            view=read_view(dut) if session.wants_view() else None,
        )
        if not session.advance(out):
            break
        _apply(writer, session.inputs())
    sim_ns = get_sim_time("ns")
    cycles = int(round(sim_ns * 1e-9 * cfg["clk_hz"]))
    result = session.finish(cycles=cycles, wall_s=time.perf_counter() - wall0, engine="rtl")
    tmp = Path(cfg["result"] + ".tmp")
    tmp.write_text(json.dumps(result))
    tmp.replace(cfg["result"])
