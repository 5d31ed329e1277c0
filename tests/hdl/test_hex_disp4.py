"""The 7-segment digits (rtl/hex_disp.vhd, rtl/hex_disp4.vhd)."""
from __future__ import annotations

import pytest

from tb.simulators import ghdl


@pytest.mark.simulator_required
def test_hex_disp4_runner():
    ghdl.build("board_hex", "hex_disp4", ghdl.rtl("hex_disp.vhd", "hex_disp4.vhd"), quiet=True)
    ghdl.run("board_hex", "hex_disp4", "tb.benches.hex_disp4", stop_time="1ms", quiet=True)
