"""The IO decoder (rtl/io_decoder.vhd) against the ISS's IO map, all 256 addresses."""
from __future__ import annotations

import pytest

from tb import ghdl


@pytest.mark.simulator_required
def test_io_decoder_runner():
    ghdl.build("board_decoder", "io_decoder", ghdl.rtl("io_decoder.vhd"), quiet=True)
    ghdl.run("board_decoder", "io_decoder", "tb.cocotb_board_decoder", stop_time="1ms", quiet=True)
