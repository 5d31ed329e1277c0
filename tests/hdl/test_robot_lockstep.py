"""Lock-step: rtl/sonar.vhd + rtl/robot_io.vhd + tb/hdl/echo_model.vhd against scomp.robot_ctrl."""
from __future__ import annotations

import pytest

from tb.simulators import ghdl

SOURCES = ["vel_control.vhd", "robot_io.vhd", "sonar.vhd", "tb/echo_model.vhd", "tb/robot_bench.vhd"]


def build_bench():
    return ghdl.build("robot_bench", "robot_bench", ghdl.rtl(*SOURCES), quiet=True)


@pytest.mark.simulator_required
@pytest.mark.parametrize("seed,tick_clks,rise_ticks,phase",
                         [(1, 4, 1000, 0), (2, 3, 1000, 7), (3, 5, 1000, 4999), (4, 4, 1000, 123),
                          (5, 4, 3, 5)])   # 3 ticks per 10 Hz period: ~1000 controller steps
def test_robot_lockstep_runner(seed, tick_clks, rise_ticks, phase):
    build_bench()
    ghdl.run("robot_bench", "robot_bench", "tb.benches.robot_lockstep",
             parameters={"TICK_CLKS": tick_clks, "RISE_TICKS": rise_ticks, "DIVIDER_PHASE": phase},
             extra_env={"RB_SEED": str(seed), "RB_SCENARIOS": "4", "RB_TICK_CLKS": str(tick_clks),
                        "RB_RISE_TICKS": str(rise_ticks), "RB_PHASE": str(phase)},
             stop_time="100ms", quiet=True)
