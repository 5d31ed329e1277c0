"""The wheels (rtl/robot_io.vhd, rtl/vel_control.vhd) in GHDL: velocity control, measurement, LPOS/RPOS."""
from __future__ import annotations

import pytest

from tb.simulators import ghdl

SOURCES = ["vel_control.vhd", "robot_io.vhd", "sonar.vhd", "tb/echo_model.vhd", "tb/robot_bench.vhd"]
TESTS = ["step_response", "low_byte_commands_and_negation", "command_acts_at_next_edge", "clamps_of_2011",
         "measurement_and_live_positions"]


@pytest.mark.simulator_required
@pytest.mark.parametrize("case", TESTS)
def test_robot_io_runner(case):
    """Each cocotb test in its own simulation; 100 ticks per 10 Hz period (the wheels do not
    depend on the ratio) so that a few hundred 10 Hz windows stay quick."""
    ghdl.build("robot_bench", "robot_bench", ghdl.rtl(*SOURCES), quiet=True)
    ghdl.run("robot_bench", "robot_bench", "tb.benches.robot_io", testcase=case,
             parameters={"TICK_CLKS": 4, "RISE_TICKS": 100, "DIVIDER_PHASE": 37},
             extra_env={"RB_TICK_CLKS": "4", "RB_RISE_TICKS": "100", "RB_PHASE": "37"},
             stop_time="100ms", quiet=True)
