"""tb/cosim/waves.py and rtl_engine.py: the wave list, the VCD compaction (the dumps themselves: test_waves.py)."""
from __future__ import annotations

import pytest

from tb.cosim.waves import compact_vcd, wave_signals, write_wave_opt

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
    assert [p.name for p in tmp_path.iterdir()] == ["rtl.vcd"]        # no temporary file left


@pytest.mark.parametrize("use", ["sim", "run"])
def test_wave_signals_name_every_signal_without_wildcards(tmp_path, use):
    write_wave_opt(tmp_path / "w.opt", use)
    lines = (tmp_path / "w.opt").read_text().splitlines()
    assert lines[0] == "$ version 1.1"
    paths = lines[1:]
    assert paths == [f"/board_sim/{p}" for p in wave_signals(use)] and len(set(paths)) == len(paths)
    assert not any(c in p for p in paths for c in "*?[")
    names = {p.rsplit("/", 1)[1] for p in paths}
    for must in ("pc_o", "ac_o", "ir_o", "io_addr", "io_data_out", "io_data_in", "io_cycle",
                 "io_write", "ledr_o", "ledg_o", "lcd_data_o", "lvelcmd_o", "rvelcmd_o", "sonaren_o",
                 "lcount_i", "rcount_i", "lpwm_duty_o", "rpwm_dir_o", "lvel_o", "sonar_pings_o",
                 *(f"hex{i}_o" for i in range(8))):
        assert must in names, must
    # the plant only in the co-simulation's dump; the per-clock CPU signals only in scomp run's
    assert ("plant_x_mm_i" in names) == (use == "sim")
    assert ("state_pos" in names) == ("fetch_o" in names) == ("lcd_line1_o" in names) == (use == "run")


@pytest.mark.simulator_required
def test_public_cocotb_route_runs_the_same(tmp_path, monkeypatch):
    """The co-simulation through cocotb's public API only (SCOMP_COSIM_PUBLIC=1: await
    Timer per step, handle.value reads and writes; tb/cosim/gpi.py says why it is not
    the default) gives the same run, byte for byte, as the default route."""
    from robot_model.course import COURSES_DIR
    from tb.cli import main

    text = (COURSES_DIR / "demo.toml").read_text()
    course = tmp_path / "demo2.toml"
    course.write_text(text.replace("time_limit_s = 300", "time_limit_s = 2"))
    files = {}
    for route in ("gpi", "public"):
        if route == "public":
            monkeypatch.setenv("SCOMP_COSIM_PUBLIC", "1")
        out = tmp_path / route
        assert main(["sim", "--course", str(course), "--run", "Right Wall", "--out", str(out), "--quiet"]) == 0
        d = out / "demo" / "Right_Wall"
        files[route] = [(d / n).read_text() for n in ("trajectory.csv", "board.log")]
    assert files["gpi"] == files["public"]
