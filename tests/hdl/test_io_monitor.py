"""The IO-access monitor (tb/hdl/io_access_monitor.vhd): clock for clock, through resets at
any clock of an instruction, its clocked form's count (the Verilator engine's, from SCOMP's
strobe) is the one SCOMP's own io_cycle/io_write strobe gives, and its event form (GHDL's
board_sim), which knows the accesses from de2_top's FETCH, IR, PC and reset only, gives the
clocked form's outputs; each step's first access lies in its step. The bench:
tb/hdl/io_monitor_bench.vhd, driven by tb/benches/io_monitor_check.py. The engines' agreement
with the ISS on a whole run: tests/system/test_student_slips.py."""
from __future__ import annotations

import json

import pytest

from scomp.toolchain.asm import assemble
from scomp.toolchain.mif import write_mif
from tb.cosim.io_monitor import UnmappedIo

#: INs and OUTs to mapped and unmapped addresses, one built at run time for every address
#: (self-modifying: IN n then OUT n, n = 0..255 in turn), a CALL/RETURN, multiplies
PROGRAM = """
Loop:   IN      &H07            ; no device
        OUT     &H01            ; LEDS
        LOAD    Word
        ADDI    1
        AND     Mask            ; IN &H00 .. IN &HFF in turn
        STORE   Word
        STORE   SlotI
        ADD     ToOut           ; the OUT of the same address
        STORE   SlotO
SlotI:  DW      0
SlotO:  DW      0
        CALL    Sub
        LOAD    ToOut
        MULT    Word
        JUMP    Loop
Sub:    OUT     &HB3            ; no device (the sonar range, no register)
        IN      &H80            ; LPOSLOW
        RETURN
Word:   DW      &H48FF
Mask:   DW      &H48FF
ToOut:  DW      &H0400
"""


#: a table of 256 bits whose eight 32-bit words all differ (the clocked form looks an
#: address up as a word, then a bit of it: a wrong word or bit shows in the counts)
SCRAMBLED_TABLE = "".join(f"{(0x9E3779B9 * (k + 1)) & 0xFFFFFFFF:08x}" for k in range(8))


@pytest.mark.simulator_required
@pytest.mark.parametrize("table", ["seed", "scrambled"])
def test_the_count_is_scomps_strobes_and_both_forms_agree(tmp_path, table: str) -> None:
    from tb.simulators import ghdl

    prog = assemble(PROGRAM, "io_monitor.asm")
    assert not prog.warnings or all("no device" in w for w in prog.warnings), prog.warnings
    sources = ghdl.rtl(*ghdl.SCOMP_FILES, "tb/io_access_monitor.vhd", "tb/io_monitor_bench.vhd")
    ghdl.build("io_monitor_bench", "io_monitor_bench", sources, quiet=True)
    mif = tmp_path / "io_monitor.mif"
    write_mif(mif, prog.words)
    result = tmp_path / "result.json"
    clk_hz, clocks = 100_000, 200_000
    cfg = {"result": str(result), "clk_hz": clk_hz, "clocks": clocks, "step_clocks": 500, "seed": 2031,
           "mapped": UnmappedIo("seed", clk_hz, 500).mapped_hex() if table == "seed" else SCRAMBLED_TABLE}
    try:
        ghdl.run("io_monitor_bench", "io_monitor_bench", "tb.benches.io_monitor_check",
                 parameters={"MEM_INIT_FILE": str(mif), "CLK_HZ": clk_hz},
                 extra_env={"IO_MONITOR_CHECK": json.dumps(cfg)}, stop_time=f"{clocks // 100 + 100}ms",
                 log_file=tmp_path / "ghdl.log", quiet=True)
    except (RuntimeError, SystemExit):
        pass
    assert result.exists(), f"no result; see {tmp_path / 'ghdl.log'}"
    r = json.loads(result.read_text())
    assert r["mismatches"] == 0, f"see {tmp_path / 'ghdl.log'}"
    assert r["resets"] > 100
    assert r["count"] == r["count_events"] == r["expected"] > 10_000
    assert r["strobes"] > r["count"] * 1.5                    # the mapped ones are not counted
    if table != "seed":
        return
    mon = UnmappedIo("seed", clk_hz, 500)
    for step in r["steps"]:
        mon.take_step(*step)                                 # each step's first lies in its step
    u = mon.summary()
    assert u["count"] == r["count"]
    mapped = mon.mapped
    listed = {int(a[2:], 16) for a in u["addresses"]}
    assert u["steps"] > 300 and len(listed) > 50 and not any(mapped[a] for a in listed)
    assert {a["op"][:3] for a in u["accesses"]} == {"IN ", "OUT"}
