"""The sonar controller (rtl/sonar.vhd) and the echo path (tb/hdl/echo_model.vhd) in GHDL."""
from __future__ import annotations

import pytest

from tb.simulators import ghdl

SOURCES = ["vel_control.vhd", "robot_io.vhd", "sonar.vhd", "tb/echo_model.vhd", "tb/robot_bench.vhd"]
TESTS = ["ping_order_masks", "tick_exact_ping", "echo_delay_contract", "no_echo_written_at_501",
         "disable_mid_ping_and_stale"]


@pytest.mark.simulator_required
@pytest.mark.parametrize("tick_clks,phase", [(4, 0), (3, 2)])
@pytest.mark.parametrize("case", TESTS)
def test_sonar_runner(case, tick_clks, phase):
    """Each cocotb test in its own simulation (each starts from power-up)."""
    ghdl.build("robot_bench", "robot_bench", ghdl.rtl(*SOURCES), quiet=True)
    ghdl.run("robot_bench", "robot_bench", "tb.benches.sonar", testcase=case,
             parameters={"TICK_CLKS": tick_clks, "RISE_TICKS": 1000, "DIVIDER_PHASE": phase},
             extra_env={"RB_TICK_CLKS": str(tick_clks), "RB_RISE_TICKS": "1000", "RB_PHASE": str(phase)},
             stop_time="200ms", quiet=True)
