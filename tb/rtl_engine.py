"""Run a co-simulation session on the RTL: the whole DE2 board in GHDL, the plant in Python.

The session is pickled before it starts and re-created inside the simulator
process by :mod:`tb.cocotb_cosim`, which steps it; the result comes back as
JSON. GHDL's own output goes to ``ghdl.log`` beside the run's results.
"""
from __future__ import annotations

import json
import pickle
import sys
from pathlib import Path

from scomp.errors import UserError
from tb import ghdl
from tb.run_rtl import BOARD_BUILD, BOARD_TOP, build_board

#: signals dumped with --waves (GHDL --read-wave-opt syntax); the plant has its own VCD.
WAVE_SIGNALS = """\
$ version 1.1
/board_sim/clk
/board_sim/key_i
/board_sim/sw_i
/board_sim/ledr_o
/board_sim/ledg_o
/board_sim/hex*_o
/board_sim/lcd_*
/board_sim/dist*_i
/board_sim/lpos_i
/board_sim/rpos_i
/board_sim/lvel_i
/board_sim/rvel_i
/board_sim/lvelcmd_o
/board_sim/rvelcmd_o
/board_sim/sonaren_o
/board_sim/pc_o
/board_sim/ac_o
/board_sim/ir_o
/board_sim/board/cpu/state
/board_sim/board/io_*
"""


def run_session_rtl(session, mif_path: Path) -> dict:
    """Run ``session`` to its end on the RTL with the firmware image ``mif_path``."""
    build_board()
    out_dir = Path(session.out_dir).resolve()
    session.out_dir = out_dir  # the simulator runs in the build folder
    out_dir.mkdir(parents=True, exist_ok=True)
    pkl = out_dir / ".session.pkl"
    result_path = out_dir / ".rtl_result.json"
    result_path.unlink(missing_ok=True)
    with open(pkl, "wb") as fh:
        pickle.dump(session, fh)
    cfg = {
        "session": str(pkl),
        "result": str(result_path),
        "clk_hz": session.clk_hz,
        "tty": bool(getattr(session, "progress", False)) and sys.stderr.isatty(),
    }
    vcd = wave_opt = None
    if session.waves:
        vcd = out_dir / "rtl.vcd"
        wave_opt = out_dir / ".waves.opt"
        wave_opt.write_text(WAVE_SIGNALS)
    log = out_dir / "ghdl.log"
    limit_s = float(session.time_limit_s) + 60.0
    try:
        ghdl.run(
            BOARD_BUILD,
            BOARD_TOP,
            "tb.cocotb_cosim",
            parameters={"CLK_HZ": session.clk_hz, "MEM_INIT_FILE": str(Path(mif_path).resolve())},
            extra_env={"SCOMP_COSIM": json.dumps(cfg), "PYTHONUNBUFFERED": "1"},
            stop_time=f"{int(limit_s * 1000)}ms",
            vcd=vcd,
            wave_opt=wave_opt,
            results_xml=out_dir / ".results.xml",
            log_file=log,
            quiet=True,
        )
    except (RuntimeError, SystemExit):
        pass
    finally:
        pkl.unlink(missing_ok=True)
        if wave_opt is not None:
            wave_opt.unlink(missing_ok=True)
    if not result_path.exists():
        tail = log.read_text(errors="replace").strip().splitlines()[-20:] if log.exists() else []
        raise UserError(f"the RTL co-simulation ended without a result; see {log}:\n" + "\n".join(tail))
    result = json.loads(result_path.read_text())
    result_path.unlink()
    return result
