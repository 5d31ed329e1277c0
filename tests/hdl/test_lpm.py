"""The LPM stand-ins (rtl/lpm_*.vhd) alone, through the cocotb runner.

The cocotb coroutines are in tb/benches/lpm.py; $LPM_SEED and $LPM_RANDOM
set the random operands (defaults 2031 and 3000).
"""
from __future__ import annotations

import pytest

from tb.simulators import ghdl

pytestmark = pytest.mark.simulator_required


def _run(build_name: str, toplevel: str, testcase: str, *, parameters=None, env=None) -> None:
    ghdl.build(build_name, toplevel, ghdl.rtl(f"{toplevel}.vhd"), quiet=True)
    ghdl.run(
        build_name,
        toplevel,
        "tb.benches.lpm",
        testcase=testcase,
        parameters=parameters,
        extra_env=env,
        stop_time="1sec",
        quiet=True,
    )


def test_lpm_mult16_runner() -> None:
    _run("lpm_mult16", "lpm_mult16", "mult_edges_and_random")


def test_lpm_divide16_runner() -> None:
    _run("lpm_divide16", "lpm_divide16", "divide_edges_and_random")


@pytest.mark.parametrize("shifttype", ["LOGICAL", "ROTATE", "ARITHMETIC"])
def test_lpm_clshift16_runner(shifttype: str) -> None:
    _run(
        f"lpm_clshift16_{shifttype.lower()}",
        "lpm_clshift16",
        "clshift_every_amount_and_random",
        parameters={"SHIFTTYPE": shifttype},
        env={"LPM_SHIFTTYPE": shifttype},
    )
