"""tb/cosim/rtl_engine.py: the wave list, the VCD compaction, the link to the simulator."""
from __future__ import annotations

import re

import pytest

from tb.cosim.rtl_engine import WAVE_SIGNALS, compact_vcd

VCD = """\
$date x $end
$timescale 1 fs $end
$scope module board_sim $end
$var reg 1 ! a $end
$var reg 4 " b[3:0] $end
$upscope $end
$enddefinitions $end
#0
0!
b0000 "
#5
#10
1!
#15
#20
#25
b0101 "
0!
#30
#35
"""


@pytest.mark.parametrize("chunk", [1, 2, 3, 5, 7, 16, 1 << 20])
def test_compact_vcd_drops_only_empty_time_stamps(tmp_path, chunk):
    p = tmp_path / "rtl.vcd"
    p.write_text(VCD)
    compact_vcd(p, chunk=chunk)
    got = p.read_text()
    # every time stamp left is followed by a value change, except the dump's last one
    assert got == VCD.replace("#5\n", "").replace("#15\n#20\n", "").replace("#30\n", "")
    assert not (tmp_path / "rtl.vcd.tmp").exists()


def test_wave_signals_name_every_signal_without_wildcards():
    lines = WAVE_SIGNALS.splitlines()
    assert lines[0] == "$ version 1.1"
    paths = lines[1:]
    assert not any(c in p for p in paths for c in "*?[")
    names = {p.rsplit("/", 1)[1] for p in paths}
    for must in ("pc_o", "ac_o", "ir_o", "state_pos", "io_addr", "io_data_out", "io_data_in", "io_cycle",
                 "io_write", "ledr_o", "ledg_o", "lcd_data_o", "lvelcmd_o", "rvelcmd_o", "sonaren_o",
                 "lcount_i", "rcount_i", "lpwm_duty_o", "rpwm_dir_o", "lvel_o", "sonar_pings_o",
                 *(f"hex{i}_o" for i in range(8)), *(f"echo{i}_ticks_i" for i in range(8))):
        assert must in names, must


@pytest.mark.simulator_required
def test_waves_hold_every_listed_signal(tmp_path):
    """A short co-simulation with --waves: rtl.vcd declares every signal of
    WAVE_SIGNALS (the CPU state too: an integer, GHDL skips enumerations) and
    has no empty time stamps left."""
    from robot_model.course import COURSES_DIR
    from tb.cli import main

    text = (COURSES_DIR / "demo.toml").read_text()
    course = tmp_path / "demo2.toml"
    course.write_text(text.replace("time_limit_s = 300", "time_limit_s = 1.2"))
    assert main(["sim", "--course", str(course), "--run", "Right Wall", "--waves",
                 "--out", str(tmp_path / "out"), "--quiet"]) == 0
    vcd = (tmp_path / "out" / "demo" / "Right_Wall" / "rtl.vcd").read_text()
    header, _, body = vcd.partition("$enddefinitions")
    declared = set(re.findall(r"\$var \w+ \d+ \S+ (\w+)", header))
    for path in WAVE_SIGNALS.splitlines()[1:]:
        assert path.rsplit("/", 1)[1] in declared, path
    assert "not handled" not in header
    assert not re.search(r"^#\d+\n#", body, re.M)
    states = set(re.findall(r"^b([01]+) " + re.escape(re.search(r"\$var \w+ \d+ (\S+) state_pos ", header)[1]) + "$",
                            body, re.M))
    assert len(states) > 5                      # the CPU went through many states
