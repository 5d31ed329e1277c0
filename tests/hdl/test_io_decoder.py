"""The IO decoder (rtl/io_decoder.vhd) against the spec's IO map: 256 addresses x 3 board profiles."""
from __future__ import annotations

import pytest

from tb.simulators import ghdl


@pytest.mark.simulator_required
@pytest.mark.parametrize("profile", [0, 1, 2])
def test_io_decoder_runner(profile):
    ghdl.build("board_decoder", "io_decoder", ghdl.rtl("io_decoder.vhd"), quiet=True)
    ghdl.run("board_decoder", "io_decoder", "tb.benches.io_decoder",
             parameters={"BOARD_PROFILE": profile}, extra_env={"BOARD_PROFILE": str(profile)},
             stop_time="1ms", quiet=True)
