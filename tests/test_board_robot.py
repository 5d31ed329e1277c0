"""The AmigoBot IO registers (rtl/robot_io.vhd): encoder latch, sonar masking, velocity clamp."""
from __future__ import annotations

import pytest

from tb import ghdl


@pytest.mark.simulator_required
def test_robot_io_runner():
    ghdl.build("board_robot", "robot_io", ghdl.rtl("robot_io.vhd"), quiet=True)
    ghdl.run("board_robot", "robot_io", "tb.cocotb_board_robot", stop_time="1ms", quiet=True)
