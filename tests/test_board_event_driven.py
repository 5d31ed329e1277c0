"""SIM_EVENT_DRIVEN (rtl/board_regs.vhd, hex_disp.vhd, robot_io.vhd, de2_top.vhd): the
simulation-only variant whose device processes sleep while idle behaves as the clocked one.

* each device's own cocotb bench passes with the generic set (the plain tests run the
  clocked, synthesizable variant);
* the whole board: the board_sim bench passes with it cleared (board_sim sets it by
  default), and a program that touches every device gives the same result, memory and
  board view both ways, and the ISS's numbers.
"""
from __future__ import annotations

import pytest

from scomp.asm import assemble
from scomp.mif import write_mif
from scomp.runner import run_iss
from tb import ghdl

pytestmark = pytest.mark.simulator_required


@pytest.mark.parametrize("build_name, toplevel, files, module", [
    ("board_hex", "hex_disp4", ("hex_disp.vhd", "hex_disp4.vhd"), "tb.cocotb_board_hex"),
    ("board_regs", "board_regs", ("board_regs.vhd",), "tb.cocotb_board_regs"),
    ("board_robot", "robot_io", ("robot_io.vhd",), "tb.cocotb_board_robot"),
])
def test_device_bench_passes_event_driven(build_name, toplevel, files, module, tmp_path):
    ghdl.build(build_name, toplevel, ghdl.rtl(*files), quiet=True)
    ghdl.run(build_name, toplevel, module, parameters={"SIM_EVENT_DRIVEN": True},
             stop_time="1ms", results_xml=tmp_path / "results.xml", quiet=True)


# tests/test_board_sim.py's program, for its bench
BOARD_SIM_PROGRAM = """\
Loop:   IN    3        ; XIO
        OUT   1        ; LEDS
        IN    0        ; SWITCHES
        OUT   7        ; GLED
        JUMP  Loop
"""


def test_board_sim_bench_passes_clocked(tmp_path):
    from tb.run_rtl import BOARD_BUILD, BOARD_TOP, build_board

    mif = tmp_path / "loop.mif"
    write_mif(mif, assemble(BOARD_SIM_PROGRAM).words)
    build_board()
    ghdl.run(BOARD_BUILD, BOARD_TOP, "tb.cocotb_board_sim",
             parameters={"CLK_HZ": 100_000, "MEM_INIT_FILE": str(mif), "SIM_EVENT_DRIVEN": False},
             extra_env={"CLK_HZ": "100000"}, stop_time="2sec",
             results_xml=tmp_path / "results.xml", quiet=True)


# Every device register, written and read back in a loop with delays of different
# lengths, results stored in a table; then halt.
EVERY_DEVICE = """\
Loop:   LOAD  I
        OUT   1          ; LEDS
        OUT   7          ; GLED
        OUT   4          ; SEVENSEG
        SHIFT 4
        OUT   5          ; SEVENSEG2
        OUT   6          ; LCD (hex)
        LOAD  I
        AND   Seven
        OUT   8          ; LCDA
        LOAD  Big
        SUB   I
        OUT   &H83       ; LVELCMD (clamped)
        LOADI -100
        ADD   I
        OUT   &H8B       ; RVELCMD
        LOAD  I
        OUT   &HB2       ; SONAREN
        IN    0          ; SWITCHES
        ISTORE Ptr
        CALL  Next
        IN    3          ; XIO
        ISTORE Ptr
        CALL  Next
        IN    2          ; TIMER
        ISTORE Ptr
        CALL  Next
        IN    &H80       ; LPOSLOW
        IN    &H81       ; LPOSHIGH
        ISTORE Ptr
        CALL  Next
        IN    &HA8       ; DIST0 (0xFFFF while its sonar is off)
        ISTORE Ptr
        CALL  Next
        IN    &HAB       ; DIST3
        ISTORE Ptr
        CALL  Next
        IN    &H83       ; an output-only register reads 0
        ISTORE Ptr
        CALL  Next
        LOAD  I          ; delay: (I mod 4) * 500 loops of 6 clocks
        AND   Three
        STORE D
Outer:  LOAD  D
        JZERO Step
        ADDI  -1
        STORE D
        LOADI 500
Inner:  ADDI  -1
        JPOS  Inner
        JUMP  Outer
Step:   LOAD  I
        ADDI  1
        STORE I
        SUB   N
        JNEG  Loop
        OUT   2          ; TIMER cleared
        IN    2
        STORE Last
Done:   JUMP  Done
Next:   LOAD  Ptr
        ADDI  1
        STORE Ptr
        RETURN
I:      DW 0
D:      DW 0
N:      DW 20
Big:    DW 300
Seven:  DW 7
Three:  DW 3
Last:   DW -1
Ptr:    DW Table
Table:  DW 0
"""


def test_every_device_same_both_ways_and_as_the_iss(monkeypatch):
    from tb import run_rtl

    words = assemble(EVERY_DEVICE).words
    real_run = ghdl.run
    results = {}
    for event_driven in (False, True):
        def run(*args, parameters=None, **kw):
            return real_run(*args, parameters={**(parameters or {}), "SIM_EVENT_DRIVEN": event_driven}, **kw)
        monkeypatch.setattr(run_rtl.ghdl, "run", run)
        results[event_driven] = run_rtl.run_program(words, 2_000_000, 100_000, switches=0x1234)
    monkeypatch.setattr(run_rtl.ghdl, "run", real_run)
    clocked, event = results[False], results[True]
    assert clocked["halted"] and event["halted"]
    assert clocked == event
    iss = run_iss(words, 2_000_000, 100_000, switches=0x1234)
    for key in ("pc", "ac", "cycles", "instructions", "halted", "memory"):
        assert event[key] == iss[key], key
    assert event["board"]["hex"] == iss["board"]["hex"] and event["board"]["ledr"] == iss["board"]["ledr"]
