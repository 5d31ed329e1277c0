"""rtl/ is real hardware: every entity passes `ghdl --synth --std=08` with no
latch and no error, has no tri-state or inout in its netlist, and (where a
row says so) GHDL infers its memory as a RAM instead of flip-flops.

One row per entity: add a line to SYNTH_ROWS (owner comments say whose).
The check needs only GHDL; the cell count in docs/scomp-rtl.md comes from
yosys on GHDL's Verilog output (see there for the command).
"""
from __future__ import annotations

import re
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from tb.simulators import ghdl
from tb.simulators.ghdl import SCOMP_FILES

pytestmark = pytest.mark.simulator_required


#: de2_top and everything under it, in analysis order (owner: board)
BOARD_FILES: tuple[str, ...] = tuple(SCOMP_FILES) + (
    "timebase.vhd", "timer.vhd", "io_decoder.vhd", "board_regs.vhd", "hex_disp.vhd", "hex_disp4.vhd",
    "slcd.vhd", "sonar.vhd", "vel_control.vhd", "robot_io.vhd", "de2_top.vhd")


@dataclass(frozen=True)
class SynthRow:
    """One synthesis check: ``top`` from ``files`` (rtl/ names, in analysis
    order) with ``generics``; ``rams``: RAMs GHDL must report as inferred."""

    top: str
    files: tuple[str, ...]
    generics: dict[str, object] = field(default_factory=dict)
    rams: int = 0

    @property
    def id(self) -> str:
        extra = "-".join(f"{k}={v}" for k, v in self.generics.items())
        return f"{self.top}[{extra}]" if extra else self.top


SYNTH_ROWS: tuple[SynthRow, ...] = (
    # owner: cpu
    SynthRow("scomp", SCOMP_FILES, rams=1),
    SynthRow("scomp", SCOMP_FILES, {"WAVE_STATE": False}, rams=1),
    SynthRow("scomp_ram", ("mif_pkg.vhd", "scomp_ram.vhd"), rams=1),
    SynthRow("lpm_mult16", ("lpm_mult16.vhd",)),
    SynthRow("lpm_divide16", ("lpm_divide16.vhd",)),
    SynthRow("lpm_clshift16", ("lpm_clshift16.vhd",), {"SHIFTTYPE": "LOGICAL"}),
    SynthRow("lpm_clshift16", ("lpm_clshift16.vhd",), {"SHIFTTYPE": "ROTATE"}),
    SynthRow("lpm_clshift16", ("lpm_clshift16.vhd",), {"SHIFTTYPE": "ARITHMETIC"}),
    # owner: board (de2_top and the board's entities)
    SynthRow("timebase", ("timebase.vhd",), {"CLK_HZ": 100_000, "DIVIDER_PHASE": 0}),
    SynthRow("timebase", ("timebase.vhd",), {"CLK_HZ": 12_500_000, "DIVIDER_PHASE": 1_234_567}),
    SynthRow("timebase", ("timebase.vhd",), {"RUNTIME_CFG": True}),    # the divider from its cfg_* ports
    SynthRow("timer", ("timer.vhd",)),
    SynthRow("io_decoder", ("io_decoder.vhd",), {"BOARD_PROFILE": 0}),
    SynthRow("io_decoder", ("io_decoder.vhd",), {"BOARD_PROFILE": 1}),
    SynthRow("io_decoder", ("io_decoder.vhd",), {"BOARD_PROFILE": 2}),
    SynthRow("board_regs", ("board_regs.vhd",)),
    SynthRow("hex_disp", ("hex_disp.vhd",)),
    SynthRow("hex_disp4", ("hex_disp.vhd", "hex_disp4.vhd")),
    SynthRow("slcd", ("slcd.vhd",), {"BOARD_PROFILE": 0}),
    SynthRow("slcd", ("slcd.vhd",), {"BOARD_PROFILE": 1}),
    SynthRow("slcd", ("slcd.vhd",), {"BOARD_PROFILE": 2}),
    # the whole board with the robot's entities (MEM_INIT_FILE ""), each profile
    SynthRow("de2_top", BOARD_FILES, {"BOARD_PROFILE": 0}, rams=3),
    SynthRow("de2_top", BOARD_FILES, {"BOARD_PROFILE": 1}, rams=3),
    SynthRow("de2_top", BOARD_FILES, {"BOARD_PROFILE": 2, "CLK_HZ": 12_500_000, "DIVIDER_PHASE": 777_777},
             rams=3),
    SynthRow("de2_top", BOARD_FILES, {"RUNTIME_CFG": True}, rams=3),   # the Verilator engine's board
    # owner: robot
    SynthRow("sonar", ("sonar.vhd",), rams=2),       # the stored readings (raw; DIST)
    SynthRow("vel_control", ("vel_control.vhd",)),
    SynthRow("vel_control", ("vel_control.vhd",), {"NEGATE_CMD": True}),
    SynthRow("robot_io", ("vel_control.vhd", "robot_io.vhd")),
)


def _generic_arg(name: str, value: object) -> str:
    if isinstance(value, bool):
        return f"-g{name}={'true' if value else 'false'}"
    return f"-g{name}={value}"


def synthesize(row: SynthRow, workdir: Path, out: str = "vhdl") -> subprocess.CompletedProcess:
    """``ghdl --synth`` of one row in ``workdir``; the netlist on stdout."""
    cmd = ["ghdl", "--synth", "--std=08", f"--out={out}",
           *(_generic_arg(k, v) for k, v in row.generics.items()),
           *(str(p) for p in ghdl.rtl(*row.files)), "-e", row.top]
    return subprocess.run(cmd, cwd=workdir, capture_output=True, text=True)


@pytest.mark.skipif(shutil.which("ghdl") is None, reason="GHDL not found")
@pytest.mark.parametrize("row", SYNTH_ROWS, ids=lambda r: r.id)
def test_synthesizes_without_latches(row: SynthRow, tmp_path: Path) -> None:
    result = synthesize(row, tmp_path)
    messages = result.stderr
    assert result.returncode == 0, f"ghdl --synth {row.id} failed:\n{messages}"
    assert "latch" not in messages.lower(), f"{row.id}: GHDL infers a latch:\n{messages}"
    assert "error" not in messages.lower(), messages
    netlist = result.stdout
    assert netlist.strip(), f"{row.id}: empty netlist"
    assert not re.search(r"\binout\b", netlist), f"{row.id}: an inout port in the netlist"
    assert not re.search(r"'Z'|\"Z+\"", netlist), f"{row.id}: a tri-state driver in the netlist"
    found = len(re.findall(r"found RAM", messages))
    assert found == row.rams, f"{row.id}: GHDL found {found} RAM(s), want {row.rams}:\n{messages}"


def test_rows_name_existing_files() -> None:
    """Every file a row names exists (a renamed file fails here first)."""
    for row in SYNTH_ROWS:
        ghdl.rtl(*row.files)
